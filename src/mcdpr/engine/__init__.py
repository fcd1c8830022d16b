"""The compiled batch engines (numba): the planar point-mass kernel (`planar`) and the kernel for
every other robot kind (`general`)."""
