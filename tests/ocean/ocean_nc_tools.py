"""Make broken or altered copies of real ROMS files (raw bytes of every variable, packing kept)."""

from __future__ import annotations

import netCDF4
import numpy as np


def copy_nc(src, dst, drop=(), replace=None, alias=None, attrs=None):
    """Copy src to dst. drop: variable names left out; replace: {name: fn(raw ndarray) -> raw ndarray};
    alias: {new_name: existing_name} written as a copy of that variable (replacing new_name);
    attrs: {name: {attribute: value}} set on the copy."""
    replace = replace or {}
    attrs_new = attrs or {}
    alias = alias or {}
    with netCDF4.Dataset(src) as s, netCDF4.Dataset(dst, "w", format="NETCDF4") as d:
        s.set_auto_maskandscale(False)
        d.setncatts({a: s.getncattr(a) for a in s.ncattrs()})
        for name, dim in s.dimensions.items():
            d.createDimension(name, None if dim.isunlimited() else len(dim))
        names = [n for n in s.variables if n not in drop and n not in alias]
        for name in names + list(alias):
            var = s.variables[alias.get(name, name)]
            attrs = {a: var.getncattr(a) for a in var.ncattrs()}
            fill = attrs.pop("_FillValue", None)
            out = d.createVariable(name, var.dtype, var.dimensions, fill_value=fill)
            out.set_auto_maskandscale(False)
            out.setncatts({**attrs, **attrs_new.get(name, {})})
            data = var[...]
            if name in replace:
                data = np.asarray(replace[name](np.array(data)), dtype=var.dtype)
            out[...] = data
    return dst


def read(path, name, **index):
    """Decoded (scale, offset, fill -> NaN) float64 array of one variable."""
    with netCDF4.Dataset(path) as ds:
        a = ds[name][...]
    return np.ma.filled(np.ma.asarray(a).astype(np.float64), np.nan)
