"""Numba kernels of the DIPM: arrays and floats in, arrays out.

Each module holds one step of the method with a documented public wrapper
(keyword-only ``where=``/``out=``) around a compiled function:

- :mod:`.cell_list`: counting-sort cell list for the neighbour search;
- :mod:`.neighbours`: the half neighbour list (Verlet list with a skin),
  its rebuild test and the columns at rest;
- :mod:`.interaction`: pair repulsion (eq. 3) and column height, each pair
  once;
- :mod:`.gravity`: bed-parallel gravity from the DEM gradient;
- :mod:`.bed_friction`: bed shear (eq. 4), implicit;
- :mod:`.motion`: the explicit step chaining gravity, interaction, friction;
- :mod:`.time_step`: the stable time step;
- :mod:`.grid_fields`: particle volume and maxima onto grid nodes;
- :mod:`.interpolate`: bilinear sampling of node fields.
"""
