"""Make the project's Python package importable when pytest runs from a clean clone."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "python"))
