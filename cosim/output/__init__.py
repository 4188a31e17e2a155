"""Results folders, HTML reports, plotting."""
