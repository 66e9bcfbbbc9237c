import os
import sys

# The tests must exercise the pip-installed package, never the source tree.
_source = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", "python"))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.getcwd()) != _source]
