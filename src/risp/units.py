"""Unit conversion at the user edge. Everything inside risp is SI and radians."""
import math

KT = 1852.0 / 3600.0  # m/s per knot
DEG = math.pi / 180.0  # rad per degree
FT = 0.3048


def kt_to_mps(v_kt):
    return v_kt * KT


def mps_to_kt(v_mps):
    return v_mps / KT


def deg_to_rad(a_deg):
    return a_deg * DEG


def rad_to_deg(a_rad):
    return a_rad / DEG
