"""What is made of a run: results, metrics, plots, comparisons against references."""
