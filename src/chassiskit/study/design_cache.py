"""An on-disk cache of verified H-infinity designs, re-verified every time one is loaded.

A verified centralized design of the full car takes tens of seconds to minutes to synthesize
(SB10FD bisection, every trial verified), the eight quarter-car designs of the hierarchical
scheme about a second each; ``chassiskit reproduce`` needs all of them on every run. This
module keeps each design's controller matrices and measured closed-loop norm in
``<cache dir>/<key>.npz`` and, on load, checks them again against the *current* generalized
plant: the controller must be stable, the closed loop (:func:`chassiskit.ride.control.hinf.closed_loop`)
stable with margin, and its H-infinity norm, measured by
:func:`chassiskit.ride.control.norms.hinf_norm_report` and certified, equal to the stored
``gamma_verified`` within :data:`GAMMA_RTOL`. A file that fails is deleted and the design is
synthesized again, so the cache can make a run faster but never change what it computes beyond
that tolerance.

The key hashes the kind of design, its arguments (vehicle parameters, options), the generalized
plant's matrices, the chassiskit version and the source text of the modules that define a
design (so editing the synthesis code invalidates the cache).

chassiskit ships the designs ``chassiskit reproduce`` needs for its presets as package data
(:func:`shipped_dir`, written by ``make designs``: :mod:`chassiskit.reproduce.ship_designs`). A design
missing from the cache folder (or failing there) is looked up there by the same key, re-verified
in the same way, and synthesized when it fails: a shipped file never decides a number without
passing the checks. Because the key holds the design code's source, any change to that code
leaves the shipped files unused (every design is synthesized again, as with an empty cache)
until they are regenerated. The shipped folder also records the designs whose synthesis failed
(``<key>.failed.json``, the error's text): a design search that meets one raises the same
:class:`~chassiskit.errors.SynthesisError` at once instead of failing again for seconds. Those
records are read only from the shipped folder, which is written by the code's own
maintainers, never from the cache folder a run writes.

A :class:`DesignCache` is a design provider (:mod:`chassiskit.ride.control.design_source`): pass
it as ``designs=`` to :func:`chassiskit.ride.control.centralized.law`,
:func:`chassiskit.ride.control.hierarchical.law`, a registry builder's options or a
:class:`chassiskit.study.case.Case`. On a miss it synthesizes through the control modules' own
in-process functions (:data:`~chassiskit.ride.control.design_source.IN_PROCESS`), which it never
replaces.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import threading
import time
from pathlib import Path

import numpy as np

from .children import ignoring_interrupts, run_ignoring_interrupts

#: Relative tolerance between the stored and the re-measured closed-loop H-infinity norm [-].
GAMMA_RTOL = 1e-3
#: Closed-loop poles must have real part below ``-STABILITY_MARGIN`` [rad/s] (as in synthesis).
STABILITY_MARGIN = 1e-6
#: Bumped when the file layout changes.
FORMAT = 1
#: Set to a non-empty value other than ``0`` to ignore the shipped designs (every design is then
#: loaded from the cache folder or synthesized), in this process and the workers it starts.
NO_SHIPPED_ENV = "CHASSISKIT_NO_SHIPPED_DESIGNS"

#: Modules whose source decides what a design is: their text is part of every key.
_SOURCE_MODULES = ("chassiskit.vehicle", "chassiskit.ride.fullcar", "chassiskit.ride.quartercar",
                   "chassiskit.ride.control.design_models", "chassiskit.ride.control.generalized_plants",
                   "chassiskit.ride.control.hinf",
                   "chassiskit.ride.control.norms", "chassiskit.ride.control.centralized",
                   "chassiskit.ride.control.hierarchical", "chassiskit.ride.control.quarter_car_designs",
                   "chassiskit.ride.control.sampled", "chassiskit.ride.discretize")


def default_dir() -> Path:
    """``$XDG_CACHE_HOME/chassiskit/designs`` (``~/.cache/chassiskit/designs`` when unset)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "chassiskit" / "designs"


#: The designs shipped with chassiskit (package data).
SHIPPED_DIR = Path(__file__).resolve().parent.parent / "data" / "designs"


def shipped_dir() -> Path | None:
    """:data:`SHIPPED_DIR`, or None when :data:`NO_SHIPPED_ENV` is set."""
    return None if os.environ.get(NO_SHIPPED_ENV, "") not in ("", "0") else SHIPPED_DIR


def _source_digest() -> str:
    import importlib

    h = hashlib.sha256()
    for name in _SOURCE_MODULES:
        mod = importlib.import_module(name)
        h.update(name.encode())
        h.update(Path(mod.__file__).read_bytes())
    return h.hexdigest()


def _canonical(obj):
    """A JSON-able, order-independent form of design arguments (vehicles, quarter cars, numbers)."""
    if hasattr(obj, "to_dict"):
        return {"type": type(obj).__name__, **_canonical(obj.to_dict())}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"type": type(obj).__name__, **_canonical(dataclasses.asdict(obj))}
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items())}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return repr(float(obj))
    if isinstance(obj, (np.integer, int, bool, str)) or obj is None:
        return obj
    return repr(obj)


def _plant_digest(plant) -> str:
    h = hashlib.sha256()
    for M in (plant.A, plant.B, plant.C, plant.D):
        a = np.ascontiguousarray(np.asarray(M, dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


@dataclasses.dataclass
class CacheStats:
    """What the cache did during a run.

    Attributes
    ----------
    hits, misses, rejected, background : int
        Designs loaded and re-verified; synthesized in this process (no valid file); files
        that failed re-verification (then synthesized); designs synthesized for this run by a
        worker process (then loaded and re-verified).
    shipped : int
        Of the hits, the designs loaded from the shipped folder (:func:`shipped_dir`).
    known_failures : int
        Designs whose synthesis failed earlier in this process or is recorded as failing in the
        shipped folder (raised at once, not attempted again).
    verify_s : float
        Time spent re-verifying loaded designs [s].
    synthesis_s : float
        Time spent synthesizing on misses in this process [s].
    """

    hits: int = 0
    misses: int = 0
    rejected: int = 0
    background: int = 0
    shipped: int = 0
    known_failures: int = 0
    verify_s: float = 0.0
    synthesis_s: float = 0.0

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class DesignCache:
    """Verified H-infinity designs on disk under ``directory`` (see the module docstring).

    Parameters
    ----------
    directory : path-like, optional
        Where the ``.npz`` files live (default :func:`default_dir`); created on first store.
    shipped : path-like or bool, optional
        Where to look for a design the folder lacks: the shipped designs (default,
        :func:`shipped_dir`), another folder, or False for none. Never written.
    """

    def __init__(self, directory=None, shipped=None):
        self.directory = Path(directory) if directory is not None else default_dir()
        self.shipped = (shipped_dir() if shipped is None or shipped is True else
                        Path(shipped) if shipped is not False else None)
        self.failures: dict[str, str] = {}  # key -> the text of the SynthesisError its synthesis raised here
        self.stats = CacheStats()
        self._memory: dict[str, tuple] = {}
        self._lock = threading.Lock()
        self._digest: str | None = None
        self.pending: dict = {}  # key -> Background job synthesizing that design into this directory
        self.notes: list[str] = []
        self._providers: dict | None = None  # kind -> the cache-routed design function (see _provided)

    # -- keys ---------------------------------------------------------------------------------
    def key(self, kind: str, args: tuple, kwargs: dict, plant) -> str:
        """Hex key of one design: kind, arguments, plant matrices, version, design-code source."""
        from .. import __version__

        if self._digest is None:
            self._digest = _source_digest()
        payload = {"format": FORMAT, "kind": kind, "args": _canonical(list(args)), "kwargs": _canonical(kwargs),
                   "plant": _plant_digest(plant), "version": __version__, "source": self._digest}
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:32]

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.npz"

    def has(self, key: str) -> bool:
        """Whether a regular file (not a link) exists for ``key`` in the folder or the shipped
        designs (not yet verified)."""
        return any(p.is_file() and not p.is_symlink() for p in self._paths(key))

    def has_shipped(self, key: str) -> bool:
        """Whether the shipped designs hold a file for ``key`` (not yet verified)."""
        return self.shipped is not None and (self.shipped / f"{key}.npz").is_file()

    def _paths(self, key: str) -> list:
        """Where the design of ``key`` may be: the folder first, then the shipped designs."""
        return [self.path(key)] + ([self.shipped / f"{key}.npz"] if self.shipped is not None else [])

    def known_failure(self, key: str) -> str | None:
        """The recorded error text when the shipped designs record ``key``'s synthesis as failing."""
        if self.shipped is None:
            return None
        fh = _open_entry(self.shipped / f"{key}.failed.json")
        if fh is None:
            return None
        try:
            with fh:
                rec = json.loads(fh.read().decode("utf-8"))
            return str(rec["error"]) if rec.get("format") == FORMAT and rec.get("key") == key else None
        except (ValueError, KeyError, TypeError, OSError):
            return None

    # -- store / load -------------------------------------------------------------------------
    def store(self, key: str, design, synthesis_s: float) -> None:
        """Write ``design`` (a verified :class:`HinfDesign`) atomically; errors writing are ignored
        (a cache that cannot be written only makes the next run slower)."""
        K = design.controller
        meta = {"gamma_verified": float(design.gamma_verified), "peak_frequency": float(design.peak_frequency),
                "gamma_target": float(design.gamma_target), "gamma_reported": float(design.gamma_reported),
                "gamma_reported_actual": float(design.gamma_reported_actual),
                "lower_gamma": float(design.lower_gamma), "source": design.source, "plant_name": design.plant_name,
                "synthesis_s": float(synthesis_s), "trials": len(design.trials), "format": FORMAT}
        self._write(key, dict(A=np.asarray(K.A, float), B=np.asarray(K.B, float), C=np.asarray(K.C, float),
                              D=np.asarray(K.D, float), rcond=np.asarray(design.rcond, float),
                              meta=np.array(json.dumps(meta, allow_nan=True))))

    def load(self, key: str, plant):
        """The design stored under ``key``, re-verified against ``plant``: ``(HinfDesign, synthesis
        seconds)``, or ``None`` when there is no file or it fails (a failing file is deleted)."""
        return self._load(key, lambda z, meta: self._verify(plant, *(np.array(z[k]) for k in ("A", "B", "C", "D", "rcond")),
                                                            meta))

    def _load(self, key: str, verify):
        """``(verify(npz, meta), synthesis seconds)`` for the file of ``key``, or ``None`` when there
        is none or it fails (then deleted); ``verify`` returns the design or ``None``."""
        for i, p in enumerate(self._paths(key)):
            fh = _open_entry(p)
            if fh is None:
                continue
            t0 = time.perf_counter()
            try:
                with fh, np.load(fh, allow_pickle=False) as z:
                    meta = json.loads(str(z["meta"]))
                    out = verify(z, meta)
            except Exception:  # unreadable, truncated, from another layout, or failing a check: treat as absent
                out = None
            self.stats.verify_s += time.perf_counter() - t0
            if out is None:
                self.stats.rejected += 1
                if i == 0:  # the shipped designs are never written
                    with contextlib.suppress(OSError):
                        p.unlink()
                continue
            self.stats.hits += 1
            if i == 1:
                self.stats.shipped += 1
            return out, float(meta["synthesis_s"])
        return None

    def store_sampled(self, key: str, design, synthesis_s: float) -> None:
        """Write a verified :class:`chassiskit.ride.control.sampled.SampledDesign` atomically (its
        discrete controller, period, latency and the discrete-time check); errors are ignored."""
        K = design.controller
        meta = {"kind": "sampled", "period_s": design.period_s, "latency_s": design.latency_s,
                "norm": design.check.norm, "spectral_radius": design.check.spectral_radius,
                "synthesis_s": float(synthesis_s), "format": FORMAT}
        self._write(key, dict(A=np.asarray(K.A, float), B=np.asarray(K.B, float), C=np.asarray(K.C, float),
                              D=np.asarray(K.D, float), meta=np.array(json.dumps(meta, allow_nan=True))))

    def _write(self, key: str, arrays: dict) -> None:
        """Write the entry whole, by rename over its name: whatever was planted there (a link, a FIFO)
        is replaced, never written through or waited on. A cache that cannot be written only makes
        the next run slower: the design stays in memory."""
        import tempfile

        path = self.path(key)
        with contextlib.suppress(OSError):
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
            try:
                with os.fdopen(fd, "wb") as fh:
                    np.savez(fh, **arrays)
                os.replace(tmp, path)
            except BaseException:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
                raise

    def load_sampled(self, key: str, plant, n_meas: int, n_con: int, period_s: float, latency_s: float, accept=None):
        """The sampled design under ``key``, re-verified in discrete time against ``plant`` (the
        continuous generalized plant; :func:`chassiskit.ride.control.sampled.verify_discrete` on its
        :func:`~chassiskit.ride.control.sampled.zoh_plant`: spectral radius < 1, norm equal to the
        stored one within :data:`GAMMA_RTOL`, controller stable) and by ``accept(K)`` if given;
        ``(SampledDesign, seconds)`` or ``None`` (a failing file is deleted)."""
        return self._load(key, lambda z, meta: self._verify_sampled(plant, *(np.array(z[k]) for k in ("A", "B", "C", "D")),
                                                                    meta, n_meas, n_con, period_s, latency_s, accept))

    @staticmethod
    def _verify_sampled(plant, A, B, C, D, meta, n_meas, n_con, period_s, latency_s, accept):
        import control

        from ..ride.control import sampled

        if meta.get("format") != FORMAT or meta.get("kind") != "sampled":
            return None
        if abs(meta["period_s"] - period_s) > 1e-12 or abs(meta["latency_s"] - latency_s) > 1e-12:
            return None
        if not all(np.all(np.isfinite(M)) for M in (A, B, C, D)):
            return None
        if A.size and np.max(np.abs(np.linalg.eigvals(A))) >= 1.0:  # every design is a stable controller
            return None
        K = control.ss(A, B, C, D, period_s)
        if accept is not None and not accept(K):
            return None
        g = float(meta["norm"])
        Gd = sampled.zoh_plant(plant, period_s, n_con, latency_s)
        check = sampled.verify_discrete(Gd, K, n_meas, n_con, g, rtol=GAMMA_RTOL)  # raises when it fails
        if abs(check.norm - g) > GAMMA_RTOL * g:
            return None
        return sampled.SampledDesign(K, None, float(period_s), float(latency_s), check)

    @staticmethod
    def _verify(plant, A, B, C, D, rcond, meta):
        import control

        from ..ride.control.hinf import HinfDesign, closed_loop
        from ..ride.control.norms import hinf_norm_report

        if meta.get("format") != FORMAT:
            return None
        for M in (A, B, C, D):
            if not np.all(np.isfinite(M)):
                return None
        if A.size and np.max(np.linalg.eigvals(A).real) >= 0:  # every cached design is a stable controller
            return None
        K = control.ss(A, B, C, D)
        cl = closed_loop(plant, K, K.ninputs, K.noutputs)
        Acl = np.asarray(cl.A, float)
        if Acl.size and np.max(np.linalg.eigvals(Acl).real) >= -STABILITY_MARGIN:
            return None
        rep = hinf_norm_report(cl)
        g = float(meta["gamma_verified"])
        if not (rep.certified and np.isfinite(rep.peak) and abs(rep.peak - g) <= GAMMA_RTOL * g):
            return None
        return HinfDesign(controller=K, closed_loop=cl, gamma_verified=float(rep.peak),
                          peak_frequency=float(rep.frequency), gamma_target=float(meta["gamma_target"]),
                          gamma_reported=float(meta["gamma_reported"]),
                          gamma_reported_actual=float(meta["gamma_reported_actual"]),
                          lower_gamma=float(meta["lower_gamma"]), trials=(), source=str(meta["source"]),
                          plant_name=f"{meta['plant_name']} (cached, re-verified)", norm=rep, rcond=rcond)

    # -- the wrapped design functions ------------------------------------------------------------
    def wrap(self, kind: str, synthesize, plant_of, load=None, store=None):
        """A replacement for ``synthesize(*args, **kwargs) -> (design, seconds)`` that goes through
        this cache; ``plant_of(*args, **kwargs)`` builds the generalized plant. ``load(key, plant,
        *args, **kwargs)`` and ``store(key, design, seconds)`` default to the continuous-time
        :meth:`load` and :meth:`store`."""
        load = load or (lambda key, plant, *a, **k: self.load(key, plant))
        store = store or self.store

        def cached(*args, **kwargs):
            plant = plant_of(*args, **kwargs)
            key = self.key(kind, args, kwargs, plant)
            with self._lock:
                if key in self._memory:
                    return self._memory[key]
            failed = self.failures.get(key)
            if failed is not None:  # failed in this run already: the same inputs fail the same way
                from ..errors import SynthesisError

                self.stats.known_failures += 1
                raise SynthesisError(failed)
            job = self.pending.pop(key, None)
            if job is not None:  # a worker is synthesizing it for this run: wait, then load its file
                try:
                    job.result()
                except Exception as exc:  # the worker failed: synthesize here instead
                    self.notes.append(f"background synthesis failed ({type(exc).__name__}: {exc}); done in-process")
            out = load(key, plant, *args, **kwargs)
            if out is not None and job is not None:
                self.stats.hits -= 1  # a design made for this run, not a reuse
                self.stats.background += 1
            if out is None:
                failed = self.known_failure(key)
                if failed is not None:
                    from ..errors import SynthesisError

                    self.stats.known_failures += 1
                    raise SynthesisError(failed)
                self.stats.misses += 1
                t0 = time.perf_counter()
                try:
                    out = synthesize(*args, **kwargs)
                except Exception as exc:
                    from ..errors import SynthesisError

                    if isinstance(exc, SynthesisError):
                        self.failures[key] = str(exc)
                    raise
                self.stats.synthesis_s += time.perf_counter() - t0
                store(key, out[0], out[1])
            with self._lock:
                self._memory[key] = out
            return out

        cached.__wrapped__ = synthesize
        cached.__doc__ = synthesize.__doc__
        return cached

    # -- the provider methods (chassiskit.ride.control.design_source) -----------------------------
    def _provided(self, kind: str):
        if self._providers is None:
            self._providers = _providers(self)
        return self._providers[kind]

    def centralized(self, car, **options):
        """:func:`chassiskit.ride.control.centralized.design_timed` through this cache: ``(design, seconds)``."""
        return self._provided("centralized")(car, **options)

    def centralized_sampled(self, car, period_s, latency_s=0.0, **options):
        """:func:`chassiskit.ride.control.centralized.sampled_design_timed` through this cache
        (a loaded design re-verified in discrete time)."""
        return self._provided("centralized_sampled")(car, period_s, latency_s, **options)

    def quarter_car(self, qc, *args, **kwargs):
        """:func:`chassiskit.ride.control.hierarchical.quarter_car_design_timed` through this cache."""
        return self._provided("quarter_car")(qc, *args, **kwargs)

    def quarter_car_sampled(self, qc, period_s, latency_s=0.0, *args, **kwargs):
        """:func:`chassiskit.ride.control.hierarchical.quarter_car_sampled_design_timed` through this
        cache (a loaded design re-verified in discrete time and on its body-mass range)."""
        return self._provided("quarter_car_sampled")(qc, period_s, latency_s, *args, **kwargs)

    def centralized_key(self, car, **options) -> str:
        """The key :meth:`centralized` uses for the centralized design of ``car`` with ``options``."""
        from ..ride.control import centralized

        return self.key("centralized", (car,), options, centralized.centralized_plant(car, **options))

    def prefetch(self, car, centralized_options: dict) -> list:
        """Start synthesizing the centralized design of ``car`` with ``centralized_options`` in a
        worker process unless a file for it exists; the wrapped design function waits for it.
        Returns the :class:`Background` jobs started (empty or one).

        Only the centralized design goes to a worker: on two cores a second worker for the eight
        quarter cars (about 1 s each) was measured no faster, as it competes with the kernel's
        first compilation in the main process.
        """
        key = self.centralized_key(car, **centralized_options)
        if self.has(key):
            return []
        job = Background(synthesize_centralized, (car.to_dict(), dict(centralized_options), str(self.directory)))
        self.pending[key] = job
        return [job]

    def prefetch_laws(self, car, dt_s: float, cases: list) -> list:
        """Start building the laws ``cases`` (``[(controller, options)]``, as
        :func:`chassiskit.study.case.build_law` takes them) in one worker process, so that their
        designs land in this cache; returns the :class:`Background` jobs started (empty or one).
        Nothing waits for it by key: call :meth:`Background.result` before the designs are needed
        (a failed or missing design is then made in-process)."""
        if not cases:
            return []
        return [Background(synthesize_laws, (car.to_dict(), float(dt_s), list(cases), str(self.directory)))]


class Background:
    """Designs synthesized into a cache folder by a worker process (spawned, so nothing of the
    parent's state is shared); :meth:`result` waits for it, :meth:`cancel` stops it.

    Parameters
    ----------
    target : callable
        The worker function, e.g. :func:`synthesize_centralized`.
    args : tuple
        Its arguments (plain data: vehicle dict, options, cache folder).
    """

    def __init__(self, target, args: tuple):
        import multiprocessing

        ctx = multiprocessing.get_context("spawn")
        # the worker ignores Ctrl-C: the command stops it (study.children)
        self.process = ctx.Process(target=run_ignoring_interrupts, args=(target, *args), name="chassiskit-hinf-synthesis",
                                   daemon=True)
        with ignoring_interrupts():  # nor does it see one while it starts
            self.process.start()

    def result(self, timeout: float | None = None) -> None:
        """Wait for the worker [s]; raises :class:`SynthesisError` if it failed or is still running."""
        from ..errors import SynthesisError

        self.process.join(timeout)
        if self.process.exitcode != 0:
            raise SynthesisError(f"background synthesis worker ended with status {self.process.exitcode}")

    def cancel(self) -> None:
        """Stop the worker if it still runs (its cache file is written atomically, so nothing partial stays)."""
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(10)


def _open_entry(path: Path):
    """A cache entry opened for reading, or None: only a regular file, never through a link, and
    without waiting on a FIFO planted at its name (``O_NOFOLLOW``, ``O_NONBLOCK``, a file-type check)."""
    import stat

    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError:  # absent, a link (ELOOP), unreadable
        return None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        return None
    return os.fdopen(fd, "rb")


def _bound(fn, args, kwargs) -> dict:
    import inspect

    b = inspect.signature(fn).bind(*args, **kwargs)
    b.apply_defaults()
    out = dict(b.arguments)
    out.update(out.pop("options", {}))
    return out


def _sampled_wrappers(cache: DesignCache, centralized, hierarchical) -> tuple:
    """The cache-routed ``centralized.sampled_design_timed`` and
    ``hierarchical.quarter_car_sampled_design_timed``: loaded designs re-verified in discrete
    time (:meth:`DesignCache.load_sampled`), quarter cars also on their body-mass range."""
    from ..ride.control import quarter_car_designs as qcd

    c_fn, q_fn = centralized.sampled_design_timed, hierarchical.quarter_car_sampled_design_timed

    def c_plant(car, period_s, latency_s=0.0, **options):
        return centralized.centralized_plant(car, **options)

    def c_load(key, plant, *args, **kwargs):
        a = _bound(c_fn, args, kwargs)
        n_meas = len(centralized.design_measurements(a)[0])
        return cache.load_sampled(key, plant, n_meas, centralized.n_controls(a), a["period_s"], a["latency_s"])

    def q_plant(*args, **kwargs):
        a = _bound(q_fn, args, kwargs)
        return hierarchical.quarter_car_plant(a["qc"], a["body_acc_weight"], a["local_design"], a["comfort_scale"],
                                              a["ecu_bandwidth_hz"])

    def q_load(key, plant, *args, **kwargs):
        a = _bound(q_fn, args, kwargs)
        qc, ld, ecu = a["qc"], a["local_design"], a["ecu_bandwidth_hz"]
        accept = None
        if ld == "robust":
            accept = lambda K: qcd.sampled_margin(K, qc, a["latency_s"], a["mass_range_kg"], a["upper_gains"], ecu) < 0
        return cache.load_sampled(key, plant, len(qcd.measurement_kinds(ld, qc.direction, ecu is not None)), 1,
                                  a["period_s"], a["latency_s"], accept)

    return (cache.wrap("centralized_sampled", c_fn, c_plant, c_load, cache.store_sampled),
            cache.wrap("quarter_car_sampled", q_fn, q_plant, q_load, cache.store_sampled))


def _providers(cache: DesignCache) -> dict:
    """The four design functions of :class:`~chassiskit.ride.control.design_source.InProcess`
    routed through ``cache``, by kind."""
    from ..ride.control import centralized, hierarchical

    c_s, q_s = _sampled_wrappers(cache, centralized, hierarchical)
    return {"centralized": cache.wrap("centralized", centralized.design_timed, centralized.centralized_plant),
            "quarter_car": cache.wrap("quarter_car", hierarchical.quarter_car_design_timed, hierarchical.quarter_car_plant),
            "centralized_sampled": c_s, "quarter_car_sampled": q_s}


def synthesize_centralized(car_dict: dict, options: dict, directory: str) -> dict:
    """Synthesize (or load) the centralized design of the vehicle ``car_dict`` (``FullCar.to_dict``)
    into the cache at ``directory``; a :class:`Background` worker. Returns the worker's
    :class:`CacheStats` as a dict."""
    from ..vehicle import from_mapping

    cache = DesignCache(directory)
    cache.centralized(from_mapping(car_dict), **options)
    return cache.stats.to_dict()


def synthesize_laws(car_dict: dict, dt_s: float, cases: list, directory: str) -> dict:
    """Build each law of ``cases`` for the vehicle ``car_dict`` with the cache at ``directory`` as
    its design provider (its designs are stored there); a :class:`Background` worker. A case whose design
    fails is skipped (the main process meets the same error and reports it)."""
    from ..errors import SynthesisError
    from ..ride import fullcar
    from ..vehicle import from_mapping
    from .case import build_law

    car = from_mapping(car_dict)
    model = fullcar.state_space(car)
    cache = DesignCache(directory)
    for name, options in cases:
        try:
            build_law(name, model, car, dt_s, dict(options, designs=cache))
        except SynthesisError:
            pass
    return cache.stats.to_dict()
