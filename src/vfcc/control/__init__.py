"""vfcc.control."""
