"""Test set-up shared by every module."""

import cpgmlp  # noqa: F401  (chooses MuJoCo's GL backend before any test imports MuJoCo)
