"""What the tests import (tests/conftest.py puts tests/ on sys.path), one module for each thing supported:

- render: node renders beside their references, the derived bound of each pixel, every render path;
- cycles: Cycles' renders beside the local model (supersampled, and exact counterparts on their passes);
- exact_spheres: Cycles' sphere primitives and the shader's analytic spheres against the exact spheres;
- light_case: one light group fed constant inputs, against core.illumination on the same inputs;
- directions: BRDF directions from angles and frames; reflection_model: one reflection model alone;
- strategies: the Hypothesis strategies of random scenes; mutations: scene files and changes to them;
- layout: a recording stand-in for UILayout, to draw panels headless; stress: the `make stress` switch.

The scripts the tests run in other processes (or load as preloads) are in tests/scripts/.
"""
