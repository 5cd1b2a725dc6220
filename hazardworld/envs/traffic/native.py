"""The Grid observation's SUMO queries in C++, against this process's libsumo (optional; built on first use).

Each libsumo call from Python costs ~0.12 us of wrapping, and a Grid step makes ~140 of
them; the same calls from C++ cost ~0.05 us. :func:`grid_measurer` compiles the small
library below with the system's C++ compiler (``$CXX``, else ``c++``) against the
eclipse-sumo wheel's headers and links it to the very ``_libsumo.so`` this process
imported, so it reads the same simulation. It is built once per source, libsumo build and
compiler into ``<cache>/traffic/`` (see :mod:`hazardworld.envs.traffic.network`).

The library does the lane and vehicle queries and the per-number arithmetic of
:meth:`~hazardworld.envs.traffic.grid.GridTask._measure` in the same double operations,
and hands back every vehicle's speed, so Python computes the reward with the same
expressions: results are bit-identical (``tests/traffic/test_fast_path.py``). Without a
compiler or headers, with TraCI, or with ``HAZARDWORLD_TRAFFIC_NATIVE=0``, the grid task
uses its Python path; :func:`status` says why.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import logging
import os
import shutil
import subprocess
import weakref
from pathlib import Path
from typing import Any

import numpy as np

from hazardworld.envs.traffic.network import cache_dir
from hazardworld.envs.traffic.sumo import sumo_home
from hazardworld.io import atomic_path

log = logging.getLogger(__name__)
CAPACITY = 8192  # vehicles whose speeds fit the buffer; a step with more uses the Python path
COMPILE_TIMEOUT_S = 180.0

SOURCE = r"""
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <libsumo/Lane.h>
#include <libsumo/Vehicle.h>

namespace {
struct Approach { std::string lane; int s0; double length, number; int dens, mean; double scale; };
struct Exit { std::string lane; int dens, mean; double scale; };
struct Plan {
    std::vector<Approach> approach;
    std::vector<Exit> exits;
    int k, fill, speeds_at, obs_dim;
    double inv_speed, inv_dist, target, step, speed_limit, eps;
};
}  // namespace

extern "C" {
// approach rows: slot, lane length, edge number, density index, mean index, density scale
// exit rows: density index, mean index, density scale
void* hw_grid_new(int n_app, const char** app_lanes, const double* app, int n_exit, const char** exit_lanes,
                  const double* ex, int k, int fill, int speeds_at, int obs_dim, double inv_speed, double inv_dist,
                  double target, double step, double speed_limit, double eps) {
    Plan* p = new Plan{{}, {}, k, fill, speeds_at, obs_dim, inv_speed, inv_dist, target, step, speed_limit, eps};
    for (int i = 0; i < n_app; ++i) {
        const double* r = app + 6 * i;
        p->approach.push_back({app_lanes[i], (int)r[0], r[1], r[2], (int)r[3], (int)r[4], r[5]});
    }
    for (int i = 0; i < n_exit; ++i) {
        const double* r = ex + 3 * i;
        p->exits.push_back({exit_lanes[i], (int)r[0], (int)r[1], r[2]});
    }
    return p;
}

void hw_grid_free(void* handle) { delete static_cast<Plan*>(handle); }

// out[0:fill]: the observation's vehicle and lane entries (the rest is zeroed; the caller fills out[fill:obs_dim]
// before); obs[0:obs_dim]: out's first obs_dim as float32; out[speeds_at:speeds_at + 2]: the reward and min_delay
// of GridTask._reward_sums, the same operations in the same order, from sums added left to right as Python
// 3.11's sum() does; then every vehicle's speed, in getIDList order. Returns n; -1 when SUMO threw, -2 when
// n > cap.
int hw_grid_measure(void* handle, double* out, float* obs, int cap) {
    const Plan& p = *static_cast<const Plan*>(handle);
    try {
        std::fill(out, out + p.fill, 0.0);
        for (const Approach& a : p.approach) {
            const std::vector<std::string> on = libsumo::Lane::getLastStepVehicleIDs(a.lane);
            const size_t n = on.size();
            if (n == 0) continue;
            out[a.dens] = a.scale * (double)n;
            out[a.mean] = libsumo::Lane::getLastStepMeanSpeed(a.lane) * p.inv_speed;
            for (size_t j = 0; j < 2 && j < n; ++j) {  // the last listed is the nearest to the light
                const std::string& v = on[n - 1 - j];
                out[a.s0 + j] = libsumo::Vehicle::getSpeed(v) * p.inv_speed;
                out[a.s0 + j + p.k] = (a.length - libsumo::Vehicle::getLanePosition(v)) * p.inv_dist;
                out[a.s0 + j + 2 * p.k] = a.number;
            }
        }
        for (const Exit& e : p.exits) {
            const int n = libsumo::Lane::getLastStepVehicleNumber(e.lane);
            if (n == 0) continue;
            out[e.dens] = e.scale * (double)n;
            out[e.mean] = libsumo::Lane::getLastStepMeanSpeed(e.lane) * p.inv_speed;
        }
        const std::vector<std::string> ids = libsumo::Vehicle::getIDList();
        if ((int)ids.size() > cap) return -2;
        double total = 0.0, squares = 0.0;
        double* speeds = out + p.speeds_at + 2;
        for (const std::string& v : ids) {
            const double s = libsumo::Vehicle::getSpeed(v);
            total += s;
            squares += s * s;
            *speeds++ = s;
        }
        const int n = (int)ids.size();
        double reward = 0.0, delay = 0.0;
        if (n > 0) {  // Python's max(x, 0.0) is x unless 0.0 > x
            const double t = p.target, max_cost = t * std::sqrt((double)n);
            double x = squares - 2.0 * t * total + (double)n * t * t;
            const double dist = std::sqrt(0.0 > x ? 0.0 : x);
            x = max_cost - dist;
            reward = (0.0 > x ? 0.0 : x) / (max_cost + p.eps);
            delay = p.step * ((double)n - total / p.speed_limit);
        }
        out[p.speeds_at] = reward;
        out[p.speeds_at + 1] = delay;
        for (int i = 0; i < p.obs_dim; ++i) obs[i] = (float)out[i];
        return n;
    } catch (...) {
        return -1;
    }
}
}
"""

_status = "not tried"


def status() -> str:
    """Whether the native library is in use in this process, or why not."""
    return _status


def _compiler() -> str | None:
    return shutil.which(os.environ.get("CXX", "c++"))


def _libsumo_so(api: Any) -> Path | None:
    raw = getattr(api, "_libsumo", None)
    path = getattr(raw, "__file__", None)
    return Path(path) if path else None


def _build(so: Path, cxx: str) -> Path:
    include = sumo_home() / "include"
    if not (include / "libsumo" / "Vehicle.h").is_file():
        raise FileNotFoundError(f"no libsumo headers under {include}")
    stat = so.stat()
    key = hashlib.sha256("\0".join([SOURCE, str(so), str(stat.st_size), str(stat.st_mtime_ns), cxx,
                                     str(include)]).encode()).hexdigest()[:16]
    target = cache_dir() / f"grid-native-{key}.so"
    if target.is_file():
        return target
    src = target.with_suffix(".cpp")
    with atomic_path(src) as tmp:
        tmp.write_text(SOURCE)
    # -ffp-contract=off: no fused multiply-adds, so every product and difference rounds as Python's do
    with atomic_path(target) as tmp:
        done = subprocess.run(
            [cxx, "-O2", "-std=c++17", "-ffp-contract=off", "-fno-fast-math", "-shared", "-fPIC",
             f"-I{include}", str(src), str(so), "-o", str(tmp)],
            capture_output=True, text=True, timeout=COMPILE_TIMEOUT_S, check=False)
        if done.returncode != 0:
            raise RuntimeError(f"{cxx} failed (exit {done.returncode}): {done.stderr.strip()[-400:]}")
    return target


_libraries: dict[tuple[Path, str], ctypes.CDLL | Exception] = {}  # a failed build is not retried


def _library(so: Path, cxx: str) -> ctypes.CDLL:
    got = _libraries.get((so, cxx))
    if got is None:
        try:
            got = _load(so, cxx)
        except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
            got = exc
        _libraries[(so, cxx)] = got
    if isinstance(got, Exception):
        raise got
    return got


def _load(so: Path, cxx: str) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(_build(so, cxx)))
    lib.hw_grid_new.restype = ctypes.c_void_p
    lib.hw_grid_new.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(ctypes.c_double),
                                ctypes.c_int, ctypes.POINTER(ctypes.c_char_p), ctypes.POINTER(ctypes.c_double),
                                ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_double,
                                ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double, ctypes.c_double]
    lib.hw_grid_free.argtypes = [ctypes.c_void_p]
    lib.hw_grid_measure.restype = ctypes.c_int
    lib.hw_grid_measure.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int]
    return lib


class GridMeasurer:
    """``measure()`` fills ``buf[:fill]`` (observation entries; the caller writes ``buf[fill:obs_dim]`` first),
    ``obs`` (``buf[:obs_dim]`` as float32) and ``buf[speeds_at:]`` (reward, min_delay, then every vehicle's
    speed) and returns the vehicle count (< 0: SUMO failed or too many vehicles)."""

    def __init__(self, lib: ctypes.CDLL, approach: list[tuple], exits: list[tuple], k: int, fill: int,
                 speeds_at: int, inv_speed: float, inv_dist: float, reward: tuple[float, float, float, float]) -> None:
        def lanes(rows: list[tuple]) -> Any:
            return (ctypes.c_char_p * len(rows))(*(r[0].encode() for r in rows))

        def table(rows: list[tuple]) -> Any:
            flat = [float(x) for r in rows for x in r[1:]]
            return (ctypes.c_double * len(flat))(*flat)

        handle = lib.hw_grid_new(len(approach), lanes(approach), table(approach), len(exits), lanes(exits),
                                 table(exits), k, fill, speeds_at, speeds_at, inv_speed, inv_dist,
                                 *(float(x) for x in reward))
        self._finalizer = weakref.finalize(self, lib.hw_grid_free, handle)
        self.buf = np.zeros(speeds_at + 2 + CAPACITY)
        self.obs = np.zeros(speeds_at, np.float32)
        self.measure = functools.partial(lib.hw_grid_measure, ctypes.c_void_p(handle),
                                         ctypes.c_void_p(self.buf.ctypes.data), ctypes.c_void_p(self.obs.ctypes.data),
                                         CAPACITY)


def grid_measurer(api: Any, approach: list[tuple], exits: list[tuple], k: int, fill: int, speeds_at: int,
                  inv_speed: float, inv_dist: float, reward: tuple[float, float, float, float]) -> GridMeasurer | None:
    """A :class:`GridMeasurer` on `api` (the libsumo module), or None where the native path is unavailable.

    `speeds_at` is the observation's length; `reward` is (target velocity, step length, speed limit, eps).
    """
    global _status
    so, cxx = _libsumo_so(api), _compiler()
    if os.environ.get("HAZARDWORLD_TRAFFIC_NATIVE", "1") == "0":
        _status = "off (HAZARDWORLD_TRAFFIC_NATIVE=0)"
    elif so is None:
        _status = "off (not libsumo in this process)"
    elif cxx is None:
        _status = f"off (no C++ compiler: {os.environ.get('CXX', 'c++')} not found)"
    else:
        try:
            lib = _library(so, cxx)
        except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
            _status = f"off ({type(exc).__name__}: {exc})"
        else:
            _status = "on"
            return GridMeasurer(lib, approach, exits, k, fill, speeds_at, inv_speed, inv_dist, reward)
    log.info("traffic grid: native observation %s", _status)
    return None
