"""vfcc.report."""
