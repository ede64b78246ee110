#!/usr/bin/env python3
"""The flight `homeward predict` computes on a GFS GRIB2 file, computed independently.

Issue 13 asks that a prediction driven by a real GFS file stay within 0.5 km of the same
computation done independently; server/tests/gfs_independent.rs compares the two. Nothing
here comes from our Rust code: the file is decoded by ecCodes (ECMWF's GRIB library,
Debian python3-eccodes), the atmosphere is built from the US Standard Atmosphere 1976
defining constants, and the flight is integrated with its own RK4.

The flight: a constant-rate ascent to the burst altitude, then a parachute descending at
v = v0·(ρ0/ρ)^k (k = ½: a rigid canopy at fixed dynamic pressure, as Tawhiri/CUSF and our
planner assume) to the ground, both drifting with the GFS wind.

Choices (documented, as the planners that define them do):
- Winds: Tawhiri's scheme. HGT, UGRD and VGRD of every isobaric level are interpolated
  linearly in time between the valid times that bracket the query (held at the ends) and
  bilinearly in latitude/longitude (held at a regional grid's edges; a global grid wraps),
  which gives each level a height at the query point; the wind is then linear in
  geopotential height between the two levels bracketing the altitude, the lowest or highest
  level's wind held outside them.
- HGT is geopotential metres, so the (geometric, GPS) altitude is converted to
  geopotential first: H = r0·z/(r0 + z), r0 = 6,356,766 m (US76).
- Motion over a sphere of radius 6,371,008.8 m + altitude (Tawhiri's equations of motion).

Prints one JSON object: burst and landing (lat_deg, lon_deg in −180..180, alt_m, t_s).
"""

import argparse
import datetime
import json
import math

import eccodes
import numpy as np

EARTH_MEAN_RADIUS_M = 6_371_008.8
US76_R0_M = 6_356_766.0  # effective Earth radius of the geopotential conversion
G0 = 9.80665
M0 = 28.9644  # kg/kmol
R_STAR = 8_314.32  # J/(kmol·K)
# (base geopotential height m, lapse rate K/m) of the US76 layers up to 86 km geometric.
US76_LAYERS = [(0.0, -0.0065), (11_000.0, 0.0), (20_000.0, 0.001), (32_000.0, 0.0028),
               (47_000.0, 0.0), (51_000.0, -0.0028), (71_000.0, -0.002)]
HGT, UGRD, VGRD = (0, 3, 5), (0, 2, 2), (0, 2, 3)  # discipline, category, number
ISOBARIC = 100


def geopotential_m(z_m):
    return US76_R0_M * z_m / (US76_R0_M + z_m)


def us76_density(z_m):
    """Density, kg/m³, at a geometric altitude: temperature and pressure integrated layer by
    layer from the sea-level values with the hydrostatic equation."""
    h = geopotential_m(min(max(z_m, -5_000.0), 86_000.0))
    t, p = 288.15, 101_325.0
    for n, (hb, lapse) in enumerate(US76_LAYERS):
        top = US76_LAYERS[n + 1][0] if n + 1 < len(US76_LAYERS) else math.inf
        dh = min(h, top) - hb  # only the first layer is entered from below its base
        if lapse == 0.0:
            p *= math.exp(-G0 * M0 * dh / (R_STAR * t))
        else:
            t_top = t + lapse * dh
            p *= (t / t_top) ** (G0 * M0 / (R_STAR * lapse))
            t = t_top
        if h < top:
            break
    return p * M0 / (R_STAR * t)


class Gfs:
    """HGT/UGRD/VGRD on isobaric levels, as arrays [time, level, var, lat, lon]."""

    def __init__(self, path):
        eccodes.codes_grib_multi_support_on()  # NCEP packs UGRD+VGRD in one message
        fields = {}
        with open(path, "rb") as f:
            while (g := eccodes.codes_grib_new_from_file(f)) is not None:
                try:
                    self._read(g, fields)
                finally:
                    eccodes.codes_release(g)
        times = sorted({k[0] for k in fields})
        levels = sorted({k[1] for k in fields}, reverse=True)  # highest pressure first
        levels = [l for l in levels if all((t, l, v) in fields for t in times for v in range(3))]
        self.times = np.array(times, dtype=float)
        self.levels_pa = levels
        self.data = np.array([[[fields[(t, l, v)] for v in range(3)] for l in levels]
                              for t in times])
        self.wraps = abs(self.lons[-1] + self.dlon - self.lons[0] - 360.0) < 1e-6
        if self.wraps:  # a global grid: its first column again, 360° on
            self.data = np.concatenate([self.data, self.data[..., :1]], axis=-1)
            self.lons = np.append(self.lons, self.lons[0] + 360.0)

    def _read(self, g, fields):
        key = tuple(eccodes.codes_get(g, k) for k in
                    ("discipline", "parameterCategory", "parameterNumber"))
        if key not in (HGT, UGRD, VGRD) or \
                eccodes.codes_get(g, "typeOfFirstFixedSurface", int) != ISOBARIC:
            return
        pa = eccodes.codes_get(g, "scaledValueOfFirstFixedSurface") * \
            10.0 ** -eccodes.codes_get(g, "scaleFactorOfFirstFixedSurface")
        date, hhmm = (eccodes.codes_get(g, k) for k in ("validityDate", "validityTime"))
        valid = datetime.datetime.strptime(f"{date:08d}{hhmm:04d}", "%Y%m%d%H%M")
        valid = valid.replace(tzinfo=datetime.timezone.utc).timestamp()
        lats = eccodes.codes_get_array(g, "latitudes")
        lons = eccodes.codes_get_array(g, "longitudes") % 360.0
        values = eccodes.codes_get_array(g, "values")
        # Put the values on ascending latitude and longitude axes, whatever the scan order.
        ulat, ulon = np.unique(np.round(lats, 6)), np.unique(np.round(lons, 6))
        grid = np.full((len(ulat), len(ulon)), np.nan)
        grid[np.searchsorted(ulat, np.round(lats, 6)), np.searchsorted(ulon, np.round(lons, 6))] = values
        assert not np.isnan(grid).any(), "not a regular latitude/longitude grid"
        self.lats, self.lons, self.dlon = ulat, ulon, ulon[1] - ulon[0]
        fields[(valid, round(pa), (HGT, UGRD, VGRD).index(key))] = grid

    def wind(self, unix_s, lat, lon, z_m):
        """(east, north) m/s at a time, place and geometric altitude."""
        wt = _weights(self.times, unix_s)
        wj = _weights(self.lats, lat)
        if self.wraps:
            lon = self.lons[0] + (lon - self.lons[0]) % 360.0
        else:  # within ±180° of a regional grid's middle: a point west of it is west
            mid = 0.5 * (self.lons[0] + self.lons[-1])
            lon = mid + (lon - mid + 180.0) % 360.0 - 180.0
        wi = _weights(self.lons, lon)
        at_point = np.zeros((len(self.levels_pa), 3))  # HGT, U, V per level at the query point
        for t, a in wt:
            for j, b in wj:
                for i, c in wi:
                    at_point += a * b * c * self.data[t, :, :, j, i]
        h = geopotential_m(z_m)
        heights = at_point[:, 0]
        if h <= heights[0]:
            return at_point[0, 1], at_point[0, 2]
        if h >= heights[-1]:
            return at_point[-1, 1], at_point[-1, 2]
        hi = int(np.argmax(heights > h))
        f = (h - heights[hi - 1]) / (heights[hi] - heights[hi - 1])
        u, v = (1 - f) * at_point[hi - 1, 1:] + f * at_point[hi, 1:]
        return u, v


def _weights(axis, x):
    """[(index, weight)] of linear interpolation on an ascending axis, held at its ends."""
    if len(axis) == 1 or x <= axis[0]:
        return [(0, 1.0)]
    if x >= axis[-1]:
        return [(len(axis) - 1, 1.0)]
    i = int(np.searchsorted(axis, x, side="right"))
    f = (x - axis[i - 1]) / (axis[i] - axis[i - 1])
    return [(i - 1, 1.0 - f), (i, f)]


def fly(gfs, launch_unix_s, state, vertical_mps, stop, dt_s):
    """RK4 in (t, lat, lon, z) until `stop(z)`, the last step cut where z crosses (linear
    within the step, a few metres of track at most)."""

    def rates(s):
        t, lat, lon, z = s
        u, v = gfs.wind(launch_unix_s + t, lat, lon, z)
        r = EARTH_MEAN_RADIUS_M + z
        return np.array([1.0, math.degrees(v / r),
                         math.degrees(u / (r * math.cos(math.radians(lat)))), vertical_mps(z)])

    s = np.array(state, dtype=float)
    while True:
        k1 = rates(s)
        k2 = rates(s + dt_s / 2 * k1)
        k3 = rates(s + dt_s / 2 * k2)
        k4 = rates(s + dt_s * k3)
        nxt = s + dt_s / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        if stop(nxt[3]):
            end = stop.alt_m
            return s + (nxt - s) * (end - s[3]) / (nxt[3] - s[3])
        s = nxt


class Reaches:
    def __init__(self, alt_m, rising):
        self.alt_m, self.rising = alt_m, rising

    def __call__(self, z):
        return z >= self.alt_m if self.rising else z <= self.alt_m


def point(s):
    t, lat, lon, z = s
    return {"t_s": t, "lat_deg": lat, "lon_deg": (lon + 180.0) % 360.0 - 180.0, "alt_m": z}


def main():
    a = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    a.add_argument("grib")
    a.add_argument("--launch-time", required=True, help="UTC, e.g. 2017-04-25T19:00:00Z")
    a.add_argument("--lat", type=float, required=True)
    a.add_argument("--lon", type=float, required=True)
    a.add_argument("--alt", type=float, required=True, help="launch altitude, m MSL")
    a.add_argument("--ascent-rate", type=float, required=True, help="m/s")
    a.add_argument("--burst-alt", type=float, required=True, help="m MSL")
    a.add_argument("--descent-rate", type=float, required=True, help="sea-level v0, m/s")
    a.add_argument("--k", type=float, default=0.5, help="density exponent of the descent law")
    a.add_argument("--ground-alt", type=float, help="m MSL (default: the launch altitude)")
    a.add_argument("--step", type=float, default=5.0, help="integration step, s")
    o = a.parse_args()
    launch = datetime.datetime.fromisoformat(o.launch_time.replace("Z", "+00:00")).timestamp()
    gfs = Gfs(o.grib)
    rho0 = us76_density(0.0)
    burst = fly(gfs, launch, (0.0, o.lat, o.lon, o.alt), lambda z: o.ascent_rate,
                Reaches(o.burst_alt, True), o.step)
    ground = o.alt if o.ground_alt is None else o.ground_alt
    landing = fly(gfs, launch, burst,
                  lambda z: -o.descent_rate * (rho0 / us76_density(z)) ** o.k,
                  Reaches(ground, False), o.step)
    print(json.dumps({"burst": point(burst), "landing": point(landing),
                      "levels": len(gfs.levels_pa), "times": len(gfs.times)}))


if __name__ == "__main__":
    main()
