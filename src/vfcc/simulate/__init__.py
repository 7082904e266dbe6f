"""vfcc.simulate."""
