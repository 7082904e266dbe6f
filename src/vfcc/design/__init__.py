"""vfcc.design."""
