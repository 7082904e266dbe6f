"""vfcc.structure."""
