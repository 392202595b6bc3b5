"""specpoly: specular polynomials compiled to C++ kernels, with their runtime and tools."""

__version__ = "0.1.0"
