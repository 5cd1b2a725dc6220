"""Command-line interface (thin: parses arguments, then calls library functions)."""
