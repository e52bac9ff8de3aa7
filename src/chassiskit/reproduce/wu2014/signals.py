"""Signal analyses of paper A's reproduction: road-to-seat responses, the driven road's PSD, and
the standard error of a std from one record."""

from __future__ import annotations

import numpy as np


def frequency_responses(car, spec, results: dict, wheel_input) -> dict:
    """Analytic passive road-to-seat responses and, per run, ``sqrt(S_seat / S_road)`` from Welch
    (``S_road`` the mean PSD of the two vertical tracks)."""
    from scipy.signal import welch

    from ...ride import fullcar

    model = fullcar.state_space(car)
    f = np.logspace(np.log10(0.3), np.log10(30.0), 300)
    tau = car.wheelbase / spec.speed_ms

    def gains(freq):
        # Corners 1, 3 ride the left track, 2, 4 the right, the rear delayed by L / v: per track
        # G_L = H_1 + H_3 exp(-j w tau), G_R = H_2 + H_4 exp(-j w tau) (vertical inputs).
        H = model.frequency_response(freq, inputs=["zr_1", "zr_2", "zr_3", "zr_4"], outputs=["seat_z_acc"])[0]
        d = np.exp(-2j * np.pi * freq * tau)
        return H, np.abs(H[0] + H[2] * d) ** 2, np.abs(H[1] + H[3] * d) ** 2

    H, gl, gr = gains(f)
    eff = np.sqrt(0.5 * (gl + gr))  # independent tracks of equal PSD
    fs = 1.0 / wheel_input.dt
    n = wheel_input.zr.shape[0]
    nper = int(min(4096, 2 ** int(np.log2(n // 4))))
    fe, S_l = welch(wheel_input.zr[:, 0], fs=fs, nperseg=nper)
    _, S_r = welch(wheel_input.zr[:, 1], fs=fs, nperseg=nper)
    fe, S_l, S_r = fe[1:], S_l[1:], S_r[1:]
    S_road = 0.5 * (S_l + S_r)
    est, S_seat = {}, {}
    for name, res in results.items():
        _, S = welch(res.channel("seat_z_acc"), fs=fs, nperseg=nper)
        S_seat[name] = S[1:]
        est[name] = np.sqrt(S[1:] / S_road)
    # Check: the passive run's seat PSD against the exact responses applied to the realised tracks'
    # PSDs (cross terms of independent tracks average out), median ratio over the ride band.
    _, gle, gre = gains(fe)
    band = (fe >= 1.0) & (fe <= 8.0)
    ratio = np.sqrt(S_seat["passive"][band] / (gle[band] * S_l[band] + gre[band] * S_r[band]))
    analytic = {f"road z_r{i + 1} -> seat": np.abs(H[i]) for i in range(4)}
    return {"f_hz": f, "analytic": analytic, "effective_passive": eff, "f_est_hz": fe, "estimated": est,
            "passive_estimate_over_exact_median": float(np.median(ratio)), "nperseg": nper}


def std_standard_error(y: np.ndarray, dt: float, nperseg: int) -> float:
    """Relative standard error of the std of a stationary Gaussian record ``y`` [-].

    ``Var(s^2) ~ (1/T) int G(f)^2 df`` for a record of length ``T`` with one-sided PSD ``G``
    (estimated by Welch with ``nperseg``), so ``SE(s)/s ~ sqrt(Var(s^2)) / (2 s^2)``.

    Parameters
    ----------
    y : ndarray
        The record [any unit].
    dt : float
        Its sampling step [s].
    nperseg : int
        Welch segment length [samples].
    """
    from scipy.signal import welch

    f, G = welch(np.asarray(y, float) - np.mean(y), fs=1.0 / dt, nperseg=min(nperseg, len(y)))
    df = f[1] - f[0]
    var = float(np.sum(G) * df)
    T = dt * len(y)
    return float(np.sqrt(np.sum(G * G) * df / T) / (2.0 * var))


def road_psd(car, spec, wheel_input) -> dict:
    """PSD of the stretch of road the car drove (front wheels' inputs, ``x = v t``) and its ISO
    8608 fit, per direction."""
    from ...ride import road

    dx = spec.speed_ms * wheel_input.dt
    out = {}
    for key, z, letter, gd0 in (("vertical", wheel_input.zr[:, 0], spec.road_class, spec.vertical_gd0),
                                ("lateral", wheel_input.yr[:, 0], spec.lateral_class, spec.horizontal_gd0)):
        nper = 2 ** int(np.log2(z.size / 4))
        n, G = road.welch_psd(z, dx, nperseg=nper)
        gd0_fit, w_fit = road.fit_class(n, G)
        out[key] = {"track": "left (wheel 1)", "class": letter, "class_gd0": gd0, "fit_gd0": gd0_fit,
                    "fit_waviness": w_fit, "fit_class": road.classify(gd0_fit), "n": n, "G": G,
                    "length_m": float(dx * (z.size - 1))}
    return out
