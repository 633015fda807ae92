"""Solar wind: radial scaling, observed (OMNI) and synthetic records."""
