"""One connection of a system: an output of one block feeding an input of another."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Connection:
    src: str
    output: str
    dst: str
    input: str

    @classmethod
    def parse(cls, item):
        """'mesh.tau_a -> pinion.tau_b' or a (src, output, dst, input) tuple."""
        if isinstance(item, Connection):
            return item
        if isinstance(item, str):
            if "->" not in item:
                raise ValueError(f"connection {item!r}: expected 'block.output -> block.input'")
            left, right = (s.strip() for s in item.split("->", 1))
            if "." not in left or "." not in right:
                raise ValueError(f"connection {item!r}: expected 'block.output -> block.input'")
            (src, out), (dst, inp) = left.split(".", 1), right.split(".", 1)
            return cls(src.strip(), out.strip(), dst.strip(), inp.strip())
        return cls(*item)

    def __str__(self):
        return f"{self.src}.{self.output} -> {self.dst}.{self.input}"
