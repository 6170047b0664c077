"""A corpus of Euler implementations for testing the property suites: each ``bug_*`` module has
one realistic bug (its docstring says which, and ``EXPECTED_FAMILY`` the family that must catch
it); each ``correct_*`` module is a careful hand-written implementation that must pass everything."""
