"""vfcc.devices."""
