"""The CPU maths without GL: the float64 reference, the error budget and its numba kernels, culling,
the light tree, the adaptive mesh, inspection."""
