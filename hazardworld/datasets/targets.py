"""What the build tops the corpora up to; the build aims at these and the datasheet states them."""

from __future__ import annotations

INVALID_TARGET = 120  # templated invalid texts top the hand-written ones up to this many
CELL_TARGET = 24  # ... and every valid cell up to this many (the requirement is 20)
# Corpus size the templates top up to. Grid: about 800 valid train texts, so the 10,000 training
# maps give 12-13 maps per text as in the research; robot: the 2,400 minimum plus a margin.
TARGET_TEXTS = {"grid": 1100, "robot": 2600}
