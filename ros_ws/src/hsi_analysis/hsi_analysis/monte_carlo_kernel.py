"""Compiled (numba) kernel of the Monte Carlo: many realisations of the single-mode MF model
through the recursion and the zero-phase filter together.

Each realisation j has its own bridge — f_j(a) = s_f,j f(a), ξ_j(a) = s_ξ,j ξ(a) with the
amplitude dependence of the trial's free decay (thesis 6.5.1, eq 6.15: properties read at
each peak of |a| for the next cycle), or constant f, ξ — and its own force
u_j(t) = u(t)(1 + ε_j(t)). The realisations are independent, so the loops run time outside
and realisation inside: the inner loops are straight-line arithmetic on contiguous arrays
(the compiler vectorises them), and the per-sample state never leaves the kernel. What
numpy did with ~16 array calls per time step (each ~1 µs of dispatch) is one pass here.

The step is the exact first-order hold of q̈ + 2ξωq̇ + ω²q = u/M (closed form of
expm([[A h, B h, 0], [0, 0, 1], [0, 0, 0]]), ``step_coefficients``), changed only at a
realisation's peaks, where it is read off a per-realisation table over the amplitude axis
(``coefficient_table``) or recomputed; a peak beyond the end of the property table the
realisation is already held at changes nothing and is skipped. The insole error is drawn
inside the kernel (``kde_draw`` of ``splitmix64``, one stream per realisation), not passed
in as a (n_t, J) array. The filter is scipy's ``sosfiltfilt`` as ``zero_phase_filter``
calls it (even extension of ``padlen`` samples, initial states ``sosfilt_zi`` times the
first sample, forward then backward) with the section update in scipy's order, four
samples at a time; the peak of the filtered response is read over the window during the
backward pass, so the filtered history is never stored.

References
----------
Thesis eq 4.3 (MF model of mode 1), 4.8–4.10 (sampled errors), 6.15 (cycle-by-cycle
properties), 4.5.2 (the Monte Carlo).
"""
from __future__ import annotations

import numpy as np
from numba import njit

# the closed-form step lives with the model library's other compiled recursions
from hsi_model.compiled_recursions import step_coefficients


@njit(cache=True, inline="always")
def _cell(x, xp):
    """lo with xp[lo] <= x < xp[lo + 1] (x strictly inside the table), the cell a bisection
    finds: guessed as on an evenly spaced table (``tabulate_dependence`` makes them so) and
    corrected by walking, so any increasing table gives the same cell."""
    n = xp.size
    lo = int((x - xp[0]) / (xp[n - 1] - xp[0]) * (n - 1))
    lo = min(max(lo, 0), n - 2)
    while lo > 0 and xp[lo] > x:
        lo -= 1
    while lo < n - 2 and xp[lo + 1] <= x:
        lo += 1
    return lo


@njit(cache=True, inline="always")
def _at(x, lo, xp, fp):
    """np.interp(x, xp, fp) for one x given its cell ``lo`` (ends held)."""
    n = xp.size
    if x <= xp[0]:
        return fp[0]
    if x >= xp[n - 1]:
        return fp[n - 1]
    hi = lo + 1
    slope = (fp[hi] - fp[lo]) / (xp[hi] - xp[lo])
    return slope * (x - xp[lo]) + fp[lo]


@njit(cache=True, inline="always")
def _properties(j, amplitude, f_scale, xi_scale, table_a, table_xi, table_f, use_table,
                f0, xi0):
    if use_table:
        lo = _cell(amplitude, table_a)  # one search for both curves (one amplitude axis)
        xi = _at(amplitude, lo, table_a, table_xi) * xi_scale[j]
        f = _at(amplitude, lo, table_a, table_f) * f_scale[j]
    else:
        xi = xi0 * xi_scale[j]
        f = f0 * f_scale[j]
    return f, min(max(xi, 0.0), 0.99)


@njit(cache=True, inline="always")
def _set(coef, j, f, xi, inv_mass, dt_s):
    p00, p01, p10, p11, ga0, ga1, gb0, gb1 = step_coefficients(f, xi, inv_mass, dt_s)
    coef[0, j] = p00
    coef[1, j] = p01
    coef[2, j] = p10
    coef[3, j] = p11
    coef[4, j] = ga0
    coef[5, j] = ga1
    coef[6, j] = gb0
    coef[7, j] = gb1
    w = 2.0 * np.pi * f
    coef[8, j] = 2.0 * xi * w
    coef[9, j] = w * w


# -- the insole error drawn inside the kernel ------------------------------------------
# 10^4 realisations x 10^4 samples are 10^8 draws of ε per trial: as numpy arrays
# (rng.integers + rng.standard_normal + a gather, then 1 + ε into a (n_t, J) array) they
# cost as much as the recursion itself. Here each realisation has its own splitmix64
# stream (seeded from the caller's numpy Generator, so a seed still fixes every draw);
# one 64-bit output gives the KDE pick (high 32 bits) and the kernel's standard normal
# by inverse transform from a table of its quantiles (low 32 bits): the draw
# samples[i] + h z of ``KdeErrorModel.draw``, the KDE sampled by composition.

GOLDEN = np.uint64(0x9E3779B97F4A7C15)
MIX_1 = np.uint64(0xBF58476D1CE4E5B9)
MIX_2 = np.uint64(0x94D049BB133111EB)
LOW_32 = np.uint64(0xFFFFFFFF)
SHIFT_32 = np.uint64(32)
TWO_POW_32 = 4294967296.0


@njit(cache=True, inline="always")
def splitmix64(state):
    """(next state, output) of the splitmix64 generator (Steele, Lea & Flood 2014)."""
    state = state + GOLDEN
    z = state
    z = (z ^ (z >> np.uint64(30))) * MIX_1
    z = (z ^ (z >> np.uint64(27))) * MIX_2
    return state, z ^ (z >> np.uint64(31))


@njit(cache=True, inline="always")
def kde_draw(bits, samples, bandwidth, normal_quantiles):
    """One KDE draw from 64 random bits: samples[i] (i uniform, high 32 bits) plus
    bandwidth × z, z standard normal by linear interpolation in ``normal_quantiles``
    (Φ⁻¹ at the cell centres (m + ½)/T; low 32 bits)."""
    # through int64: uint64 → float has no vector instruction, int64 → float has
    hi = np.int64(bits >> SHIFT_32)
    lo = np.int64(bits & LOW_32)
    pick = samples[(hi * samples.size) >> 32]
    n_q = normal_quantiles.size
    pos = min(max(lo * (n_q / TWO_POW_32) - 0.5, 0.0), n_q - 1.0)
    m = min(np.int64(pos), n_q - 2)
    frac = pos - m
    z = normal_quantiles[m] + frac * (normal_quantiles[m + 1] - normal_quantiles[m])
    return pick + bandwidth * z


SCALE_NONE, SCALE_GIVEN, SCALE_DRAWN = 0, 1, 2


@njit(cache=True)
def draw_many(states, samples, bandwidth, normal_quantiles, n_t):
    """(n_t, J) KDE draws exactly as ``responses`` makes them (its ``_scales`` minus the 1;
    realisation j from states[j], advanced in place): for the sampler's statistical tests."""
    out = np.empty((n_t, states.size))
    scale = np.empty(states.size)
    no_scale = np.ones((1, 1))
    pick = np.empty(states.size, dtype=np.int64)
    cell = np.empty(states.size, dtype=np.int64)
    frac = np.empty(states.size)
    for k in range(n_t):
        _scales(k, SCALE_DRAWN, no_scale, states, samples, bandwidth, normal_quantiles, scale,
                False, pick, cell, frac)
        for j in range(states.size):
            out[k, j] = scale[j] - 1.0
    return out


@njit(cache=True)
def coefficient_table(f_scale, xi_scale, table_a, table_xi, table_f, refine, inv_mass, dt_s):
    """(amplitudes (M,), coefficients (J, M, 10)): every realisation's step coefficients
    (``_set``'s ten) at the table's amplitudes and ``refine`` − 1 evenly spaced points inside
    each of its cells, M = refine (n − 1) + 1.

    Under the insole noise |a| peaks at about one sample in eight, and an exact update
    (two interpolations, exp, cos, sin, sqrt, divisions) at every peak cost more than the
    recursion itself; reading the coefficients off this table (linear between its points,
    ends held as the property table's) costs a fraction. ξ and f are linear inside a table
    cell, so the only approximation is the coefficients' curvature over 1/refine of a cell,
    and it falls as 1/refine²: on a simulated trial the peaks moved by at most 2e-11
    (relative) at refine 1; on a steeper table (unit test) 7e-7 at 1, 5e-8 at 4.
    """
    n = table_a.size
    m_points = refine * (n - 1) + 1
    grid = np.empty(m_points)
    for c in range(n - 1):
        for r in range(refine):
            grid[c * refine + r] = table_a[c] + (table_a[c + 1] - table_a[c]) * r / refine
    grid[m_points - 1] = table_a[n - 1]
    # the unscaled curves at the grid once; each realisation scales them (as _properties)
    xi_grid, f_grid = np.empty(m_points), np.empty(m_points)
    for m in range(m_points):
        lo = _cell(grid[m], table_a)
        xi_grid[m] = _at(grid[m], lo, table_a, table_xi)
        f_grid[m] = _at(grid[m], lo, table_a, table_f)
    coefs = np.empty((f_scale.size, m_points, 10))
    for j in range(f_scale.size):
        for m in range(m_points):
            f = f_grid[m] * f_scale[j]
            xi = min(max(xi_grid[m] * xi_scale[j], 0.0), 0.99)
            p00, p01, p10, p11, ga0, ga1, gb0, gb1 = step_coefficients(f, xi, inv_mass, dt_s)
            w = 2.0 * np.pi * f
            row = coefs[j, m]
            row[0], row[1], row[2], row[3] = p00, p01, p10, p11
            row[4], row[5], row[6], row[7] = ga0, ga1, gb0, gb1
            row[8], row[9] = 2.0 * xi * w, w * w
    return grid, coefs


@njit(cache=True, inline="always")
def _lerp_row(coef, j, row, lo, frac):
    """coef[:, j] = (1 − frac) × point lo + frac × point lo + 1 of realisation j's table
    ``row`` (``coefficient_table``'s coefficients of one realisation, flattened)."""
    base = lo * 10
    for c in range(10):
        below = row[base + c]
        coef[c, j] = below + frac * (row[base + 10 + c] - below)


@njit(cache=True, inline="always")
def _set_from_even_table(coef, j, amplitude, grid, rows, inv_step):
    """coef[:, j] at ``amplitude`` off an evenly spaced grid (1/spacing ``inv_step``): the
    cell and the fraction from one multiplication, ends held.

    Kept apart from the search of an uneven grid: with both in one function the compiler
    computed the search's divisions on every call (33 against 10 ns per update)."""
    n = grid.size
    pos = min(max((amplitude - grid[0]) * inv_step, 0.0), n - 1.0)
    lo = min(np.int64(pos), n - 2)
    _lerp_row(coef, j, rows[j], lo, pos - lo)


@njit(cache=True, inline="always")
def _set_from_searched_table(coef, j, amplitude, grid, rows):
    """coef[:, j] at ``amplitude`` off any increasing grid (cell searched), ends held."""
    n = grid.size
    if amplitude <= grid[0]:
        lo, frac = 0, 0.0
    elif amplitude >= grid[n - 1]:
        lo, frac = n - 2, 1.0
    else:
        lo = _cell(amplitude, grid)
        frac = (amplitude - grid[lo]) / (grid[lo + 1] - grid[lo])
    _lerp_row(coef, j, rows[j], lo, frac)


@njit(cache=True)
def set_from_table(coef, j, amplitude, grid, coefs, inv_step):
    """coef[:, j] = realisation j's coefficients at ``amplitude`` from ``coefficient_table``'s
    (grid, coefs), as the kernel reads them at a peak (``inv_step`` > 0: an evenly spaced
    grid, ``inverse_spacing``; 0: searched)."""
    rows = coefs.reshape((coefs.shape[0], coefs.shape[1] * coefs.shape[2]))
    if inv_step > 0.0:
        _set_from_even_table(coef, j, amplitude, grid, rows, inv_step)
    else:
        _set_from_searched_table(coef, j, amplitude, grid, rows)


@njit(cache=True)
def responses(force_n, scale_mode, force_scale, states, kde_samples, bandwidth,
              normal_quantiles, f_scale, xi_scale, table_a, table_xi, table_f,
              use_table, f0, xi0, inv_mass, output_shape, peak_shape, dt_s, history,
              tabulated, grid, coefs, grid_inv_step=0.0):
    """φ_out q̈(t) of every realisation into ``history`` (n_t, J).

    force_n (n_t,) modal force, N, times 1 + ε_j(t) by ``scale_mode``: SCALE_NONE (no
    error), SCALE_GIVEN (``force_scale`` (n_t, J) holds 1 + ε_j(t)) or SCALE_DRAWN (ε
    drawn here from the KDE ``kde_samples``, ``bandwidth``, realisation j's stream
    ``states[j]``, advanced in place; ``kde_draw``). f_scale, xi_scale (J,) the sampled
    property factors; table_* the amplitude dependence (antinode acceleration m/s², ξ,
    f Hz) when ``use_table``, else f0, xi0 constant; peak_shape: |φ| at the antinode,
    where the table's amplitude is read; ``tabulated``: the updates at the peaks read the
    step coefficients off ``coefficient_table``'s (grid, coefs) instead of computing them
    (``grid_inv_step``: 1/spacing of an evenly spaced grid, else 0; ``inverse_spacing``).

    One pass over the realisations per time step does the force, the step, the output
    and the peak test (branch-free, so it vectorises); only the rare property updates at
    a peak branch.
    """
    n_t, n_j = history.shape
    coef = np.empty((10, n_j))
    rows = coefs.reshape((coefs.shape[0], coefs.shape[1] * coefs.shape[2]))  # a view
    q = np.zeros(n_j)
    v = np.zeros(n_j)
    u_prev = np.empty(n_j)
    h0 = np.empty(n_j)          # |a| at the antinode two samples back, and one back
    h1 = np.empty(n_j)
    peak = np.zeros(n_j, dtype=np.bool_)
    listed = np.empty(n_j, dtype=np.int64)
    # which end of the table a realisation's properties are held at (-1 below, +1 above,
    # 0 inside): another peak beyond the same end would write the very same numbers
    held = np.zeros(n_j, dtype=np.int8)
    a_low, a_high = table_a[0], table_a[table_a.size - 1]
    scale = np.ones(n_j)
    pick = np.empty(n_j, dtype=np.int64)   # _scales' work arrays
    cell = np.empty(n_j, dtype=np.int64)
    frac = np.empty(n_j)
    p00, p01, p10, p11 = coef[0], coef[1], coef[2], coef[3]
    ga0, ga1, gb0, gb1 = coef[4], coef[5], coef[6], coef[7]
    damp, stiff = coef[8], coef[9]
    for j in range(n_j):
        f, xi = _properties(j, 0.0, f_scale, xi_scale, table_a, table_xi, table_f,
                            use_table, f0, xi0)
        _set(coef, j, f, xi, inv_mass, dt_s)
        held[j] = np.int8(0.0 >= a_high) - np.int8(0.0 <= a_low)
    _scales(0, scale_mode, force_scale, states, kde_samples, bandwidth, normal_quantiles, scale,
            force_n[0] == 0.0, pick, cell, frac)
    for j in range(n_j):
        u_prev[j] = force_n[0] * scale[j]
        history[0, j] = u_prev[j] * inv_mass * output_shape  # at rest: q̈ = u/M
        h0[j] = u_prev[j] * inv_mass * peak_shape  # (signed, as the cycle-by-cycle model)
        h1[j] = h0[j]           # so the first shift (k = 1) leaves h0 as it is
    for k in range(1, n_t):
        _scales(k, scale_mode, force_scale, states, kde_samples, bandwidth, normal_quantiles,
                scale, force_n[k] == 0.0, pick, cell, frac)
        fk = force_n[k]
        check = use_table and k >= 2
        n_peaks = 0
        for j in range(n_j):
            u = fk * scale[j]
            qn = p00[j] * q[j] + p01[j] * v[j] + ga0[j] * u_prev[j] + gb0[j] * u
            vn = p10[j] * q[j] + p11[j] * v[j] + ga1[j] * u_prev[j] + gb1[j] * u
            q[j] = qn
            v[j] = vn
            acc = u * inv_mass - damp[j] * vn - stiff[j] * qn
            history[k, j] = acc * output_shape
            u_prev[j] = u
            # a peak of |a| at the antinode ends a cycle: the next uses ξ, f at that amplitude;
            # a peak beyond the end of the table the properties are already held at changes
            # nothing (about half the peaks under the insole noise), so it is not listed
            a_now = abs(acc * peak_shape)
            a_peak = h1[j]
            is_peak = check & (a_peak > h0[j]) & (a_peak >= a_now)
            end = np.int8(a_peak >= a_high) - np.int8(a_peak <= a_low)
            change = is_peak & ((end == 0) | (end != held[j]))
            held[j] = end if change else held[j]
            peak[j] = change
            n_peaks += change
            h0[j] = a_peak
            h1[j] = a_now
        if n_peaks:
            # the changed realisations listed without a branch per lane (under the insole
            # noise |a| peaks at ~1 sample in 8, at random lanes: a branch would mispredict)
            n_listed = 0
            for j in range(n_j):
                listed[n_listed] = j
                n_listed += peak[j]
            for i in range(n_listed):
                j = listed[i]
                if tabulated and grid_inv_step > 0.0:
                    _set_from_even_table(coef, j, h0[j], grid, rows, grid_inv_step)
                elif tabulated:
                    _set_from_searched_table(coef, j, h0[j], grid, rows)
                else:
                    f, xi = _properties(j, h0[j], f_scale, xi_scale, table_a, table_xi,
                                        table_f, use_table, f0, xi0)
                    _set(coef, j, f, xi, inv_mass, dt_s)


@njit(cache=True, inline="always")
def _scales(k, scale_mode, force_scale, states, kde_samples, bandwidth, normal_quantiles,
            scale, force_is_zero, pick, cell, frac):
    """1 + ε_j at time step k for every realisation, into ``scale`` (J,); drawn ones are
    not drawn where the force is zero (``scale`` is then left as it was).

    A draw is ``kde_draw`` of ``splitmix64``'s output, written out in two passes over the
    realisations with the work arrays ``pick``, ``cell`` (J,) int64 and ``frac`` (J,): the
    generator and the index arithmetic first (it vectorises: 64-bit multiplies), then the
    table reads (the compiler does not vectorise reads at computed indices on this CPU,
    and one loop with both ran all of it scalar, 3.1 against 1.8 ns per draw). The same
    operations in the same order, so the same bits as ``kde_draw``."""
    if scale_mode == SCALE_GIVEN:
        for j in range(scale.size):
            scale[j] = force_scale[k, j]
    elif scale_mode == SCALE_DRAWN:
        if force_is_zero:   # u = 0 (walker off the deck, the free tail): ε changes nothing
            return
        n_s = kde_samples.size
        n_q = normal_quantiles.size
        for j in range(scale.size):
            states[j], bits = splitmix64(states[j])
            hi = np.int64(bits >> SHIFT_32)
            lo = np.int64(bits & LOW_32)
            pick[j] = (hi * n_s) >> 32
            pos = min(max(lo * (n_q / TWO_POW_32) - 0.5, 0.0), n_q - 1.0)
            m = min(np.int64(pos), n_q - 2)
            cell[j] = m
            frac[j] = pos - m
        for j in range(scale.size):
            m = cell[j]
            z = normal_quantiles[m] + frac[j] * (normal_quantiles[m + 1] - normal_quantiles[m])
            scale[j] = 1.0 + (kde_samples[pick[j]] + bandwidth * z)


@njit(cache=True, inline="always")
def _extended(i, padlen, n_t):
    """Row of the history that sample i of its even extension by ``padlen`` samples at
    each end reads (scipy's ``padtype="even"``)."""
    if i < padlen:
        return padlen - i
    if i < padlen + n_t:
        return i - padlen
    return n_t - 2 - (i - padlen - n_t)


@njit(cache=True)
def filtered_peaks(history, n_window, sos, zi, padlen, out, forward):
    """max over the first ``n_window`` samples of |sosfiltfilt(sos, history, axis=0,
    padtype="even", padlen=padlen)| per realisation, into ``out`` (J,); ``forward``
    (n_t + 2 padlen, J) is the caller's work array for the forward pass (reused from
    chunk to chunk: a fresh one per chunk was a fresh mapping of pages from the system).
    Both passes take four samples at a time (``_sections_block``), the rest one by one."""
    n_t, n_j = history.shape
    n_sec = sos.shape[0]
    n_ext = n_t + 2 * padlen
    state = np.empty((n_sec, 2, n_j))
    for s in range(n_sec):
        for j in range(n_j):
            x0 = history[padlen, j]  # first sample of the even extension
            state[s, 0, j] = zi[s, 0] * x0
            state[s, 1, j] = zi[s, 1] * x0
    block = np.empty((4, n_j))
    x = np.empty(n_j)
    n_blocks = n_ext // 4
    for b in range(n_blocks):
        for t in range(4):
            src = _extended(4 * b + t, padlen, n_t)
            for j in range(n_j):
                block[t, j] = history[src, j]
        _sections_block(sos, state, block)
        for t in range(4):
            for j in range(n_j):
                forward[4 * b + t, j] = block[t, j]
    for i in range(4 * n_blocks, n_ext):
        src = _extended(i, padlen, n_t)
        for j in range(n_j):
            x[j] = history[src, j]
        _sections(sos, state, x)
        for j in range(n_j):
            forward[i, j] = x[j]
    for s in range(n_sec):
        for j in range(n_j):
            y0 = forward[n_ext - 1, j]
            state[s, 0, j] = zi[s, 0] * y0
            state[s, 1, j] = zi[s, 1] * y0
    for j in range(n_j):
        out[j] = 0.0
    stop = padlen + min(n_window, n_t)
    i = n_ext - 1           # backward, down to the first sample of the record
    while i - 3 >= padlen:
        for t in range(4):
            for j in range(n_j):
                block[t, j] = forward[i - t, j]
        _sections_block(sos, state, block)
        for t in range(4):
            if i - t < stop:
                for j in range(n_j):
                    out[j] = max(out[j], abs(block[t, j]))
        i -= 4
    while i >= padlen:
        for j in range(n_j):
            x[j] = forward[i, j]
        _sections(sos, state, x)
        if i < stop:
            for j in range(n_j):
                out[j] = max(out[j], abs(x[j]))
        i -= 1


@njit(cache=True, inline="always")
def _section(c, s0, s1, x):
    """Sample x through one section (coefficients c = (b0, b1, b2, a1, a2), states s0, s1)
    in scipy sosfilt's update order: (y, new s0, new s1). The one place of the formula."""
    y = c[0] * x + s0
    return y, c[1] * x - c[3] * y + s1, c[2] * x - c[4] * y


@njit(cache=True, inline="always")
def _cascade4(c0, c1, c2, c3, st, x):
    """Sample x through four sections (states st = their (s0, s1) in order):
    (y, new states)."""
    y, a0, a1 = _section(c0, st[0], st[1], x)
    y, b0, b1 = _section(c1, st[2], st[3], y)
    y, d0, d1 = _section(c2, st[4], st[5], y)
    y, e0, e1 = _section(c3, st[6], st[7], y)
    return y, (a0, a1, b0, b1, d0, d1, e0, e1)


@njit(cache=True, inline="always")
def _sections_block(sos, state, block):
    """Four consecutive samples (rows of ``block`` (4, J), in place) of every realisation
    through the cascade, four sections per pass (``padded_sections``).

    A section group's states are read and written once per four samples, not once per
    sample: with one sample per pass the state traffic (two loads and two stores per
    section and sample) bounded the filter; four samples per pass took 10–25 % off."""
    n_j = block.shape[1]
    for g in range(0, sos.shape[0], 4):
        c0 = (sos[g, 0], sos[g, 1], sos[g, 2], sos[g, 4], sos[g, 5])
        c1 = (sos[g + 1, 0], sos[g + 1, 1], sos[g + 1, 2], sos[g + 1, 4], sos[g + 1, 5])
        c2 = (sos[g + 2, 0], sos[g + 2, 1], sos[g + 2, 2], sos[g + 2, 4], sos[g + 2, 5])
        c3 = (sos[g + 3, 0], sos[g + 3, 1], sos[g + 3, 2], sos[g + 3, 4], sos[g + 3, 5])
        for j in range(n_j):
            st = (state[g, 0, j], state[g, 1, j], state[g + 1, 0, j], state[g + 1, 1, j],
                  state[g + 2, 0, j], state[g + 2, 1, j], state[g + 3, 0, j],
                  state[g + 3, 1, j])
            y0, st = _cascade4(c0, c1, c2, c3, st, block[0, j])
            y1, st = _cascade4(c0, c1, c2, c3, st, block[1, j])
            y2, st = _cascade4(c0, c1, c2, c3, st, block[2, j])
            y3, st = _cascade4(c0, c1, c2, c3, st, block[3, j])
            block[0, j], block[1, j], block[2, j], block[3, j] = y0, y1, y2, y3
            state[g, 0, j], state[g, 1, j] = st[0], st[1]
            state[g + 1, 0, j], state[g + 1, 1, j] = st[2], st[3]
            state[g + 2, 0, j], state[g + 2, 1, j] = st[4], st[5]
            state[g + 3, 0, j], state[g + 3, 1, j] = st[6], st[7]


@njit(cache=True, inline="always")
def _biquad(c, s0, s1, j, x):
    """``_section`` on sample x of realisation j, its states in the rows s0, s1."""
    y, s0[j], s1[j] = _section(c, s0[j], s1[j], x)
    return y


@njit(cache=True, inline="always")
def _sections(sos, state, x):
    """One sample of every realisation through the cascade (scipy sosfilt's update order).

    Four sections per pass over the realisations (``sos`` padded with identity sections
    to a multiple of four, ``padded_sections``: y = x + 0 exactly, so the numbers do not
    change): a realisation's sample stays in a register through the four, where one
    section per pass stored and reloaded it between sections (memory operations, not
    arithmetic, bounded the filter). Realisations innermost so the loop vectorises; the
    coefficients and state rows are taken out of the arrays before it."""
    for g in range(0, sos.shape[0], 4):
        c0 = (sos[g, 0], sos[g, 1], sos[g, 2], sos[g, 4], sos[g, 5])
        c1 = (sos[g + 1, 0], sos[g + 1, 1], sos[g + 1, 2], sos[g + 1, 4], sos[g + 1, 5])
        c2 = (sos[g + 2, 0], sos[g + 2, 1], sos[g + 2, 2], sos[g + 2, 4], sos[g + 2, 5])
        c3 = (sos[g + 3, 0], sos[g + 3, 1], sos[g + 3, 2], sos[g + 3, 4], sos[g + 3, 5])
        s00, s01, s10, s11 = state[g, 0], state[g, 1], state[g + 1, 0], state[g + 1, 1]
        s20, s21, s30, s31 = state[g + 2, 0], state[g + 2, 1], state[g + 3, 0], state[g + 3, 1]
        for j in range(x.size):
            y = _biquad(c0, s00, s01, j, x[j])
            y = _biquad(c1, s10, s11, j, y)
            y = _biquad(c2, s20, s21, j, y)
            x[j] = _biquad(c3, s30, s31, j, y)


def inverse_spacing(grid: np.ndarray, rtol: float = 1e-9) -> float:
    """1/spacing of an evenly spaced ``grid`` (every step within ``rtol`` of the mean, as a
    ``np.linspace`` table refined by ``coefficient_table`` is), else 0.0 (the kernel then
    searches the cell)."""
    steps = np.diff(grid)
    if steps.size == 0 or not np.all(steps > 0):
        return 0.0
    mean = (grid[-1] - grid[0]) / steps.size
    return float(1.0 / mean) if np.all(np.abs(steps - mean) <= rtol * mean) else 0.0


def padded_sections(sos: np.ndarray, zi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sos, zi) padded with identity sections (b0 = a0 = 1, zero state) to a multiple of
    four rows, for ``_sections``."""
    extra = (-sos.shape[0]) % 4
    identity = np.zeros((extra, 6))
    identity[:, 0] = identity[:, 3] = 1.0
    return (np.ascontiguousarray(np.vstack([sos, identity])),
            np.ascontiguousarray(np.vstack([zi, np.zeros((extra, 2))])))


@njit(cache=True)
def peaks(history, n_window, out):
    """max over the first ``n_window`` samples of |history| per realisation."""
    n_j = history.shape[1]
    for j in range(n_j):
        out[j] = 0.0
    for k in range(min(n_window, history.shape[0])):
        for j in range(n_j):
            if abs(history[k, j]) > out[j]:
                out[j] = abs(history[k, j])


__all__ = ["SCALE_DRAWN", "SCALE_GIVEN", "SCALE_NONE", "coefficient_table", "draw_many",
           "filtered_peaks", "inverse_spacing", "kde_draw", "padded_sections", "peaks", "responses",
           "set_from_table",
           "splitmix64",
           "step_coefficients"]
