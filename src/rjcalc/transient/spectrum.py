"""What a sampled orbit says: spectrum, amplitude, trend (docs/methods.md, docs/conventions.md).

Spectrum: complex FFT of ``z = x + i y``.

A rotor orbit is written as a sum of whirl components ``z(t) = sum_k A_k e^{i nu_k t}``; a
component with ``nu_k > 0`` whirls forward (with the spin), ``nu_k < 0`` backward. The FFT of the
complex signal keeps the two apart (a real FFT of ``x`` or ``y`` would fold them together).

The orbit is sampled on a uniform grid, its mean removed and weighted by the periodic Hann window
``w_n = (1 - cos(2 pi n / N)) / 2`` (Harris 1978, Proc. IEEE 66, §4, eq. (27a)). Amplitudes are
normalised by the window sum (coherent gain), so a component lying on a bin is read with its true
amplitude ``|A_k|``; a peak between bins is corrected by Grandke's two-bin interpolation for the
Hann window (Grandke 1983, IEEE Trans. Instrum. Meas. 32, 350–355), exact for an isolated tone.

Shares of the spectrum are shares of *energy* ``sum |X_k|^2``: by Parseval the windowed energy of
a tone does not depend on where it falls between bins, whereas a sum of bin amplitudes does.

Amplitude: the zero-to-peak radius ``max |z - mean z|`` (docs/conventions.md;
:func:`orbit_amplitude`).
Trend: whether the non-synchronous part of the motion grows or decays over a window
(:func:`nonperiodic_trend`), which separates a self-excited whirl from a dying transient.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

#: Bins of the periodic Hann main lobe on each side of a tone lying on a bin.
HANN_HALF_LOBE_BINS = 1


@dataclass(frozen=True, slots=True)
class Spectrum:
    """Two-sided amplitude spectrum of a complex orbit.

    frequency: (n,) whirl frequency [rad/s], ascending, negative = backward whirl;
    amplitude: (n,) zero-to-peak amplitude of each bin [m] (window-normalised ``|X_k|``);
    resolution: bin spacing [rad/s]; energy_gain: ``N sum w^2 / (sum w)^2`` (3/2 for Hann), the
    spectral energy ``sum_k |X_k|^2`` of a unit tone wherever it falls (Parseval).
    """

    frequency: npt.NDArray[np.float64]
    amplitude: npt.NDArray[np.float64]
    resolution: float
    energy_gain: float

    def tone_amplitude(self, mask: npt.NDArray[np.bool_]) -> float:
        """Amplitude [m] of the single tone with the energy of the bins of ``mask`` (n,):
        ``sqrt(sum |X_k|^2 / energy_gain)``, the rms content of a band as one tone."""
        if self.energy_gain == 0.0:
            return 0.0
        return float(np.sqrt(np.sum(self.amplitude[mask] ** 2) / self.energy_gain))

    def energy_share(self, mask: npt.NDArray[np.bool_]) -> float:
        """Share of the spectral energy ``sum |X_k|^2`` in the bins selected by ``mask`` (n,).

        0 for an empty or all-zero spectrum.
        """
        energy = self.amplitude**2
        total = float(np.sum(energy))
        return float(np.sum(energy[mask])) / total if total > 0.0 else 0.0

    def peak(self, mask: npt.NDArray[np.bool_] | None = None) -> tuple[float, float]:
        """Frequency [rad/s] and amplitude [m] of the largest peak among the bins of ``mask``.

        Refined between bins by Grandke's Hann interpolation: with ``X_k`` the largest bin and
        ``X_l`` its larger neighbour, ``alpha = |X_l|/|X_k|``, the tone sits at
        ``delta = (2 alpha - 1)/(alpha + 1)`` bins from ``k`` towards ``l`` and its amplitude is
        ``|X_k| / W(delta)``, ``W(delta) = sinc(delta)/(1 - delta^2)``. Returns (0, 0) for an
        empty selection or a zero spectrum.
        """
        amp = self.amplitude if mask is None else np.where(mask, self.amplitude, 0.0)
        if amp.size == 0 or not np.any(amp > 0.0):
            return 0.0, 0.0
        k = int(np.argmax(amp))
        left = self.amplitude[k - 1] if k > 0 else 0.0
        right = self.amplitude[k + 1] if k + 1 < amp.size else 0.0
        side, neighbour = (1.0, right) if right >= left else (-1.0, left)
        alpha = neighbour / self.amplitude[k]
        delta = (2.0 * alpha - 1.0) / (alpha + 1.0) if alpha > 0.5 else 0.0
        gain = np.sinc(delta) / (1.0 - delta**2)
        frequency = self.frequency[k] + side * delta * self.resolution
        return float(frequency), float(self.amplitude[k] / gain)


def orbit_spectrum(z: npt.ArrayLike, dt: float) -> Spectrum:
    """Hann-windowed two-sided spectrum of a complex orbit ``z`` (n,) sampled every ``dt`` [s].

    ``X_k = sum_n (z_n - mean z) w_n e^{-2 pi i k n / N} / sum_n w_n``; frequencies
    ``2 pi k / (N dt)`` [rad/s], shifted to ascending order. Fewer than two samples give an empty
    spectrum.
    """
    z = np.asarray(z, dtype=complex)
    n = z.size
    if n < 2:
        return Spectrum(np.zeros(0), np.zeros(0), 0.0, 0.0)
    window = 0.5 * (1.0 - np.cos(2.0 * np.pi * np.arange(n) / n))
    coefficients = np.fft.fft((z - z.mean()) * window) / window.sum()
    frequency = 2.0 * np.pi * np.fft.fftfreq(n, dt)
    return Spectrum(
        frequency=np.fft.fftshift(frequency),
        amplitude=np.fft.fftshift(np.abs(coefficients)),
        resolution=2.0 * np.pi / (n * dt),
        energy_gain=float(n * np.sum(window**2) / window.sum() ** 2),
    )


def harmonic_mask(
    spectrum: Spectrum, fundamental: float, half_width: float
) -> npt.NDArray[np.bool_]:
    """Bins (n,) within ``half_width`` [rad/s] of a multiple ``k * fundamental``, k any integer.

    The width is at least the Hann main lobe (``HANN_HALF_LOBE_BINS`` bins) so that a tone on a
    harmonic is counted whole.
    """
    width = max(half_width, HANN_HALF_LOBE_BINS * spectrum.resolution)
    order = np.round(spectrum.frequency / fundamental)
    return np.abs(spectrum.frequency - order * fundamental) <= width * (1.0 + 1e-9)


def nonperiodic_trend(xy: npt.NDArray[np.float64], samples_per_revolution: int) -> float:
    """Growth of the non-synchronous motion over an orbit (2, n) sampled uniformly in spin.

    ``d(t) = z(t) - z(t - T)`` (T the spin period) removes every spin-periodic component, any
    harmonic content included; the result is rms(d) over the second half of ``d`` over rms(d)
    over the first half: ~1 for a sustained whirl, < 1 for a decaying one, > 1 for a growing
    one; 1 when there is nothing to compare (fewer than two revolutions, or ``d = 0``).
    """
    z = xy[0] + 1j * xy[1]
    d = np.abs(z[samples_per_revolution:] - z[:-samples_per_revolution])
    half = d.size // 2
    if half == 0:
        return 1.0
    first, second = np.sqrt(np.mean(d[:half] ** 2)), np.sqrt(np.mean(d[-half:] ** 2))
    return float(second / first) if first > 0.0 else 1.0


def orbit_amplitude(xy: npt.NDArray[np.float64]) -> float:
    """``max |z - mean z|`` [m] of an orbit (2, n), the maximum refined by a parabola through
    the three samples around it (error O(h^4) instead of O(h^2) for a smooth orbit)."""
    if xy.shape[1] < 3:
        return 0.0
    radius2 = np.sum((xy - xy.mean(axis=1, keepdims=True)) ** 2, axis=0)
    k = int(np.argmax(radius2))
    if k == 0 or k == radius2.size - 1:  # at an end of the window: no neighbour to fit
        return float(math.sqrt(radius2[k]))
    lo, mid, hi = radius2[k - 1 : k + 2]
    curvature = lo - 2.0 * mid + hi  # <= 0: mid is the largest; vertex within half a sample
    peak = mid if curvature >= 0.0 else mid - 0.125 * (hi - lo) ** 2 / curvature
    return float(math.sqrt(peak))


def orbit_change(xy: npt.NDArray[np.float64], samples_per_revolution: int) -> float:
    """How far an orbit (2, n) sampled uniformly in spin is from steady: the larger change,
    between its first and its last ``R // 2`` whole revolutions (R revolutions in the window),
    of its amplitude (:func:`orbit_amplitude`) and of its centre ``mean z``, over the amplitude
    of the whole window (relative). Whole revolutions, so that a spin-periodic orbit gives ~0;
    a start transient still dying out, or a slow drift (a soft support mode far below the spin,
    which a spectrum of the window puts in its mean), show up here even when the spectrum calls
    the motion synchronous. 0 with fewer than two revolutions."""
    half = (xy.shape[1] // samples_per_revolution // 2) * samples_per_revolution
    whole = orbit_amplitude(xy)
    if half == 0 or whole == 0.0:
        return 0.0
    first, second = xy[:, :half], xy[:, -half:]
    amplitude = abs(orbit_amplitude(second) - orbit_amplitude(first))
    centre = float(np.hypot(*(second.mean(axis=1) - first.mean(axis=1))))
    return max(amplitude, centre) / whole
