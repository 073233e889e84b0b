"""A map's flat parameter vector and its blocks: the layout both maps share (kernel.MAP_BLOCKS,
field.FIELD_BLOCKS), a tuple of (name, size) in the vector's order."""
from __future__ import annotations


def split(p, blocks: tuple[tuple[str, int], ...]) -> tuple:
    """The slices of the flat vector p, one per block, in the blocks' order."""
    slices, offset = [], 0
    for _, size in blocks:
        slices.append(p[offset : offset + size])
        offset += size
    return tuple(slices)
