#!/usr/bin/python3
"""Writes pair_forces.txt: the reference pair forces of every contact law part, computed in
50-digit decimal arithmetic from the formulas (README, contact laws), independently of the C++
code. tests/test_contact_laws.cpp reads the table; regenerate with
    /usr/bin/python3 tests/reference/pair_forces.py > tests/reference/pair_forces.txt
Each line: law, its two parameters (linear: k, 0; hertz: E, nu), the pair (overlap delta and
effective radius R*, exact doubles), then force, energy, dF/ddelta and the Mindlin k_t (hertz),
each the double nearest to the exact value.
"""
from decimal import Decimal as D, getcontext

getcontext().prec = 50

def exact(x):  # the exact value of a double, as a Decimal
    return D(float(x))

def hertz_row(E, nu, overlap, R):
    E, nu, overlap, R = map(exact, (E, nu, overlap, R))
    Es = E / (2 * (1 - nu * nu))
    Gs = E / (4 * (2 - nu) * (1 + nu))
    a = (R * overlap).sqrt()
    force = D(4) / 3 * Es * R.sqrt() * overlap ** D("1.5")
    energy = D(8) / 15 * Es * R.sqrt() * overlap ** D("2.5")
    return force, energy, 2 * Es * a, 8 * Gs * a

def linear_row(k, overlap, R):
    k, overlap = exact(k), exact(overlap)
    return k * overlap, k * overlap * overlap / 2, k, D(0)

# pair geometries (overlap, R*): equal radii of 1 mm (R* = 0.5 mm) and unequal ones, overlaps
# from 1e-6 to 3e-2 of the radius; the last ones are dyadic (r_i = r_j = 2^-10 m, distance
# 2^-9 - overlap exactly), for the force-pass kernels, whose geometry is then exact too.
geometries = [(2e-9, 5e-4), (1e-6, 5e-4), (5e-5, 5e-4), (3e-6, 6e-4), (7.5e-4, 4e-3), (1.234e-7, 3.3e-4),
              (2.0 ** -20, 2.0 ** -11), (2.0 ** -17, 2.0 ** -11), (3 * 2.0 ** -22, 2.0 ** -11)]
print("# law  p1  p2  overlap  effective_radius  force  energy  stiffness  tangential_stiffness")
for overlap, R in geometries:
    for k in (1e5, 3.7e7):
        f, e, s, t = linear_row(k, overlap, R)
        print(f"linear {k!r} 0 {overlap!r} {R!r} {float(f)!r} {float(e)!r} {float(s)!r} {float(t)!r}")
    for E, nu in ((7e10, 0.25), (2.2e9, 0.3), (1e6, 0.0), (5e8, 0.49)):
        f, e, s, t = hertz_row(E, nu, overlap, R)
        print(f"hertz {E!r} {nu!r} {overlap!r} {R!r} {float(f)!r} {float(e)!r} {float(s)!r} {float(t)!r}")
