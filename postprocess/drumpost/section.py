"""The axially averaged cross-section of a drum on a regular grid: the one input of measure.py.

Cell (j, i) of the arrays (row j along y, column i along x) has its centre at
(x0 + i h, y0 + j h). `open_frac` is the fraction of the axial samples of that cell that lie in
the flow domain (0: inside the wall or outside the mesh); fill and the fill-weighted velocity
(flux_x, flux_y: fill times velocity, m/s) are averaged over those open samples only, so flat
end walls or a mesh's missing corners do not dilute them."""
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Section:
    fill: np.ndarray        # (ny, nx) grain fraction 0..1
    flux_x: np.ndarray      # (ny, nx) fill * u_x, m/s
    flux_y: np.ndarray      # (ny, nx) fill * u_y, m/s
    open_frac: np.ndarray   # (ny, nx) fraction of the samples inside the flow domain
    h: float                # grid spacing, m
    x0: float               # x of the centre of column 0, m
    y0: float               # y of the centre of row 0, m
    centre: tuple           # drum axis (x, y), m
    radius: float           # inner radius, m
    omega: float            # angular velocity, rad/s (counter-clockwise seen from +z)
    time: float             # simulated time, s
    source: str = ""        # where it was read from
    kind: str = ""          # "lbm" or "openfoam"
    extra: dict = field(default_factory=dict)  # further (ny, nx) fields: speed, pressure, viscosity, ...

    def centre_index(self):
        """The drum axis in (fractional) cell indices (i along x, j along y)."""
        return (self.centre[0] - self.x0) / self.h, (self.centre[1] - self.y0) / self.h

    def extent(self):
        """[xmin, xmax, ymin, ymax] of the cells' outer edges, m (for imshow)."""
        ny, nx = self.fill.shape
        return [self.x0 - 0.5 * self.h, self.x0 + (nx - 0.5) * self.h,
                self.y0 - 0.5 * self.h, self.y0 + (ny - 0.5) * self.h]

    def velocity(self):
        """(u_x, u_y) of the grains, m/s: the flux over the fill (0 where there are none)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            ux = np.where(self.fill > 1e-6, self.flux_x / self.fill, 0.0)
            uy = np.where(self.fill > 1e-6, self.flux_y / self.fill, 0.0)
        return ux, uy
