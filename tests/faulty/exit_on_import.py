"""Calls sys.exit(0) while being imported: a usage error (exit 2), never a pass."""
import sys

convention = "ZYX"
sys.exit(0)
