"""vfcc.hazards."""
