"""Layer 9, viz: meshcat playback, live and as a standalone HTML file."""
