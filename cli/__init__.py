"""The click front end of scanline (installed as renderer.cli): render, check, validate, diff,
stability, accuracy, bench."""
