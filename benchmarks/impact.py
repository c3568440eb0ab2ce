"""``python -m benchmarks.impact RUN [RUN ...]`` (coarse to fine): the impact section's
tables (benchmarks/sections/impact.py) for dam_impact runs made already."""
import sys

from .sections.impact import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
