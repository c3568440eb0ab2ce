"""Everything about walls and open boundaries: wall shapes, the wall models (single layer,
dummy rows), wall pressure, reflection and penetration counting.

A boundary is an object with the hooks the step calls; a case builds only the boundaries
it uses.
"""
