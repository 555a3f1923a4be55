"""The click front end of scanline: render, validate, diff."""
