"""vfcc.study."""
