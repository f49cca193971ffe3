"""Compiled step loops of conventional inverse simulation.

Integration method (Hess; Rutherford & Thomson's GENISA): at each step, Newton-Raphson on the
four controls, held over the step, so that the model integrated over the step meets the
desired outputs at the step's end. Tracked outputs (mode 0, the default):

    g_i = (v_e,i - v_des,i) + (x_e,i - x_des,i) / T_c      i = north, east, down
    g_4 = (psi_dot - psi_dot_des) + (psi - psi_des) / T_c  (heading constraint), or
    g_4 = v - V sin(beta_des)                              (sideslip constraint)

i.e. position and heading are met through first-order error dynamics on a velocity-level
output. Matching positions directly (mode 1, classic GENISA) gives each output relative
degree two with a zero-order hold, whose sampling zero sits at z = -1: the inverse then
carries an undamped alternating (Nyquist) oscillation of the controls that grows worse as
the step shrinks (Lu, Murray-Smith & Thomson). The velocity-level outputs have relative
degree one and no sampling zero; the position error is driven to zero with time constant T_c.

Differentiation method (Thomson & Bradley): at each time point the equations of motion are
solved algebraically for the controls and the attitudes so that the body accelerations
equal those of the desired trajectory; angular rates and accelerations follow from backward
differences of the attitude solution.
"""
import math

import numpy as np
from numba import njit

from .integrate import rk4_step
from .layout import NX, NY, S
from .rhs import evaluate

OK = 0
NEWTON_FAILED = 1
MODEL_FAILED = 2
STOPPED_AT_LIMIT = 3  # optional early stop at the first control outside [stop_lo, stop_hi]


@njit(cache=True)
def _earth_velocity(x):
    phi, th, psi = x[S.phi], x[S.theta], x[S.psi]
    cph, sph, cth, sth = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    cps, sps = math.cos(psi), math.sin(psi)
    u, v, w = x[S.u], x[S.v], x[S.w]
    ve = np.empty(3)
    ve[0] = cth * cps * u + (sph * sth * cps - cph * sps) * v + (cph * sth * cps + sph * sps) * w
    ve[1] = cth * sps * u + (sph * sth * sps + cph * cps) * v + (cph * sth * sps - sph * cps) * w
    ve[2] = -sth * u + sph * cth * v + cph * cth * w
    return ve


@njit(cache=True)
def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _step_residual(t, x, u, p, dt, substeps, pos_d, vel_d, psi_d, psid_d, beta_d, sideslip, tc, mode,
                   xn, g):
    """Integrate one step with u held; fill xn and the output error g. False on model failure."""
    h = dt / substeps
    xs = x.copy()
    ok = True
    tt = t
    for _ in range(substeps):
        ok &= rk4_step(tt, xs, u, p, h, xn)
        xs[:] = xn
        tt += h
    if not ok:
        return False
    for i in range(NX):
        if not math.isfinite(xn[i]):
            return False
    ve = _earth_velocity(xn)
    if mode == 0:
        for i in range(3):
            g[i] = (ve[i] - vel_d[i]) + (xn[S.xe + i] - pos_d[i]) / tc
    else:
        for i in range(3):
            g[i] = xn[S.xe + i] - pos_d[i]
    if sideslip:
        vb = math.sqrt(xn[S.u] ** 2 + xn[S.v] ** 2 + xn[S.w] ** 2)
        g[3] = xn[S.v] - vb * math.sin(beta_d)
    else:
        phi, th = xn[S.phi], xn[S.theta]
        psid = (xn[S.q] * math.sin(phi) + xn[S.r] * math.cos(phi)) / math.cos(th)
        e = _wrap(xn[S.psi] - psi_d)
        if mode == 0:
            g[3] = (psid - psid_d) + e / tc
        else:
            g[3] = e
    return True


@njit(cache=True)
def inverse_integration(x0, u0, p, t, pos, vel, psi, psi_dot, beta, sideslip, tc, mode, tol, max_iter,
                        substeps, k_start, k_end, stop_lo, stop_hi):
    """Integration-based inverse simulation over grid indices k_start .. k_end.

    Returns (X (N, NX), Ucmd (N, 4), iterations (N,), residual (N,), status, fail_index).
    Ucmd[k] is the control held on [t[k], t[k+1]); the last row repeats the previous one.
    Rows outside k_start..k_end are left as NaN. A control outside [stop_lo, stop_hi] ends the
    loop with STOPPED_AT_LIMIT (pass +-inf to solve through breaches): PRISM uses it so a
    candidate that breaches costs only the stretch up to its breach.
    """
    n = t.shape[0]
    X = np.full((n, NX), np.nan)
    Uc = np.full((n, 4), np.nan)
    its = np.zeros(n, dtype=np.int64)
    res = np.full(n, np.nan)
    X[k_start] = x0
    x = x0.copy()
    u = u0.copy()
    xn = np.empty(NX)
    g = np.empty(4)
    gp = np.empty(4)
    J = np.empty((4, 4))
    fd = 1e-6
    status = OK
    fail = -1
    for k in range(k_start, k_end):
        dt = t[k + 1] - t[k]
        converged = False
        total = 0
        for attempt in range(2):  # a failed attempt rebuilds the Jacobian at the last iterate
            if not _step_residual(t[k], x, u, p, dt, substeps, pos[k + 1], vel[k + 1], psi[k + 1],
                                  psi_dot[k + 1], beta[k + 1], sideslip, tc, mode, xn, g):
                break
            for j in range(4):
                up = u.copy()
                up[j] += fd
                _step_residual(t[k], x, up, p, dt, substeps, pos[k + 1], vel[k + 1], psi[k + 1],
                               psi_dot[k + 1], beta[k + 1], sideslip, tc, mode, xn, gp)
                for i in range(4):
                    J[i, j] = (gp[i] - g[i]) / fd
            for it in range(max_iter):
                total += 1
                if not _step_residual(t[k], x, u, p, dt, substeps, pos[k + 1], vel[k + 1], psi[k + 1],
                                      psi_dot[k + 1], beta[k + 1], sideslip, tc, mode, xn, g):
                    break
                gn = 0.0
                for i in range(4):
                    gn = max(gn, abs(g[i]))
                res[k] = gn
                if gn < tol:
                    converged = True
                    break
                du = np.linalg.solve(J, -g)
                big = 0.0
                for i in range(4):
                    big = max(big, abs(du[i]))
                if big > 0.05:  # trust region: at most ~3 deg per iteration
                    du *= 0.05 / big
                u += du
            if converged:
                break
        its[k] = total
        if not converged:
            status = NEWTON_FAILED if np.all(np.isfinite(u)) else MODEL_FAILED
            fail = k
            Uc[k] = u
            break
        Uc[k] = u
        x[:] = xn
        X[k + 1] = x
        stop = False
        for i in range(4):
            if u[i] < stop_lo[i] or u[i] > stop_hi[i]:
                stop = True
        if stop:
            status = STOPPED_AT_LIMIT
            fail = k
            break
    if status == OK and k_end > k_start:
        Uc[k_end] = Uc[k_end - 1]
    return X, Uc, its, res, status, fail


@njit(cache=True)
def _euler_to_body(phi, th, dphi, dth, dpsi):
    p = dphi - dpsi * math.sin(th)
    q = dth * math.cos(phi) + dpsi * math.sin(phi) * math.cos(th)
    r = -dth * math.sin(phi) + dpsi * math.cos(phi) * math.cos(th)
    return p, q, r


@njit(cache=True)
def _diff_residual(z, x_prev, w_prev, dt, acc_e, vel_e, psi_d, beta_d, sideslip, p, xw, g):
    """Equations of motion at one time point for the unknowns z (controls, phi, theta[, psi])."""
    phi = z[4]
    th = z[5]
    psi = z[6] if sideslip else psi_d
    cph, sph, cth, sth = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    cps, sps = math.cos(psi), math.sin(psi)
    # earth -> body direction cosines (rows: body axes)
    d00, d01, d02 = cth * cps, cth * sps, -sth
    d10, d11, d12 = sph * sth * cps - cph * sps, sph * sth * sps + cph * cps, sph * cth
    d20, d21, d22 = cph * sth * cps + sph * sps, cph * sth * sps - sph * cps, cph * cth
    ub = d00 * vel_e[0] + d01 * vel_e[1] + d02 * vel_e[2]
    vb = d10 * vel_e[0] + d11 * vel_e[1] + d12 * vel_e[2]
    wb = d20 * vel_e[0] + d21 * vel_e[1] + d22 * vel_e[2]
    dphi = (phi - x_prev[S.phi]) / dt
    dth = (th - x_prev[S.theta]) / dt
    dpsi = _wrap(psi - x_prev[S.psi]) / dt
    pr, qr, rr = _euler_to_body(phi, th, dphi, dth, dpsi)
    xw[:] = x_prev
    xw[S.u], xw[S.v], xw[S.w] = ub, vb, wb
    xw[S.p], xw[S.q], xw[S.r] = pr, qr, rr
    xw[S.phi], xw[S.theta], xw[S.psi] = phi, th, psi
    xd = np.empty(NX)
    y = np.empty(NY)
    ok = evaluate(0.0, xw, z[:4], p, xd, y)
    # body-axis components of the desired earth acceleration
    ax = d00 * acc_e[0] + d01 * acc_e[1] + d02 * acc_e[2]
    ay = d10 * acc_e[0] + d11 * acc_e[1] + d12 * acc_e[2]
    az = d20 * acc_e[0] + d21 * acc_e[1] + d22 * acc_e[2]
    g[0] = xd[S.u] + (qr * wb - rr * vb) - ax
    g[1] = xd[S.v] + (rr * ub - pr * wb) - ay
    g[2] = xd[S.w] + (pr * vb - qr * ub) - az
    g[3] = (xd[S.p] - (pr - w_prev[0]) / dt) * 10.0  # rad/s^2 scaled to ~ m/s^2 at the rotor tip
    g[4] = (xd[S.q] - (qr - w_prev[1]) / dt) * 10.0
    g[5] = (xd[S.r] - (rr - w_prev[2]) / dt) * 10.0
    if sideslip:
        V = math.sqrt(ub * ub + vb * vb + wb * wb)
        g[6] = vb - V * math.sin(beta_d)
    return ok, xd


@njit(cache=True)
def inverse_differentiation(x0, u0, p, t, pos, vel, acc, psi, beta, sideslip, tol, max_iter):
    """Differentiation-based inverse simulation (Thomson & Bradley) over the whole grid.

    States not set by the algebraic solution (rotorspeed, engine, inflow states) are
    integrated forward with the trapezoidal rule. Returns (X, U, iterations, residual,
    status, fail_index); U[k] is the control at t[k].
    """
    n = t.shape[0]
    nz = 7 if sideslip else 6
    X = np.full((n, NX), np.nan)
    Uo = np.full((n, 4), np.nan)
    its = np.zeros(n, dtype=np.int64)
    res = np.full(n, np.nan)
    X[0] = x0
    Uo[0] = u0
    res[0] = 0.0
    z = np.empty(nz)
    z[:4] = u0
    z[4] = x0[S.phi]
    z[5] = x0[S.theta]
    if sideslip:
        z[6] = x0[S.psi]
    xw = np.empty(NX)
    g = np.empty(nz)
    gp = np.empty(nz)
    J = np.empty((nz, nz))
    xd_prev = np.empty(NX)
    yv = np.empty(NY)
    evaluate(0.0, x0, u0, p, xd_prev, yv)
    status = OK
    fail = -1
    fd = 1e-6
    for k in range(1, n):
        dt = t[k] - t[k - 1]
        xp = X[k - 1]
        w_prev = np.array([xp[S.p], xp[S.q], xp[S.r]])
        converged = False
        total = 0
        for it in range(max_iter):
            total += 1
            ok, xd = _diff_residual(z, xp, w_prev, dt, acc[k], vel[k], psi[k], beta[k], sideslip, p, xw, g)
            gn = 0.0
            for i in range(nz):
                gn = max(gn, abs(g[i]))
            res[k] = gn
            if not ok or not math.isfinite(gn):
                break
            if gn < tol:
                converged = True
                break
            for j in range(nz):
                zp = z.copy()
                zp[j] += fd
                _diff_residual(zp, xp, w_prev, dt, acc[k], vel[k], psi[k], beta[k], sideslip, p, xw, gp)
                for i in range(nz):
                    J[i, j] = (gp[i] - g[i]) / fd
            dz = np.linalg.solve(J, -g)
            big = 0.0
            for i in range(nz):
                big = max(big, abs(dz[i]))
            if big > 0.05:
                dz *= 0.05 / big
            z += dz
        its[k] = total
        if not converged:
            status = NEWTON_FAILED
            fail = k
            break
        ok, xd = _diff_residual(z, xp, w_prev, dt, acc[k], vel[k], psi[k], beta[k], sideslip, p, xw, g)
        xk = xw.copy()
        xk[S.xe] = pos[k, 0]
        xk[S.ye] = pos[k, 1]
        xk[S.ze] = pos[k, 2]
        for s in (S.omega, S.lam0, S.lam1s, S.lam1c, S.qe, S.xgov):
            xk[s] = xp[s] + 0.5 * dt * (xd_prev[s] + xd[s])
        X[k] = xk
        Uo[k] = z[:4]
        evaluate(t[k], xk, z[:4], p, xd_prev, yv)
    return X, Uo, its, res, status, fail
