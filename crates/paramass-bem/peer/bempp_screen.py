"""Peer screen: bempp-cl's Laplace hypersingular operator on our open-sheet family meshes.

Broadside mode of a zero-thickness sheet (unit normal n, velocity e_x, density rho = 1):
find mu in V_h (continuous P1, dofs on the free edge excluded, so mu = 0 there) with

    <W mu, v> = -<n.e_x, v>    for all v in V_h            (Maue form)

and lambda11 = rho * |int mu (n.e_x) dS| = rho * f^T W^{-1} f, f_i = int (n.e_x) phi_i dS.
bempp's W (laplace.hypersingular, the weak form (1/4pi) int int curl u . curl v / |x - y|)
is symmetric positive definite on V_h (checked: the Cholesky factorisation succeeds and the
diagonal is positive), so int mu n_x from the system above is -f^T W^{-1} f < 0 and the added
mass is its negative, rho f^T W^{-1} f > 0. Sheet and normals are the flat triangles of the
mesh (n piecewise constant), as in our solver.

Assembly: dense ("default_nonlocal" = DenseAssembler), numba device interface, double
precision, bempp's default quadrature orders (regular 4, singular 4). Solve: scipy Cholesky.

Usage: bempp_screen.py <mesh.obj> [<mesh.obj> ...] [--exact E] [--warmup mesh.obj] [--reps k]
Each OBJ (from `cargo run --release -p paramass-bem --example export_family`) holds
`v x y z` and `f i j k` (1-based) lines. The warm-up mesh (default: the first mesh) is
solved once untimed in the same process to take numba's JIT compilation out of the timings;
every mesh is then solved k times (default 1) and the fastest wall time is reported (assembly
+ solve + the cheap grid/space/rhs set-up) with its process CPU time (all threads) and the
1-minute load average. One line per mesh:
BEMPP <obj> tris <M> dofs <n> l11 <v> err_pct <..> t_total <..> t_assembly <..> t_solve <..>
  ... cpu <..> reps <k> all_walls <..> load1 <..>
"""

import os
import sys
import time

import numpy as np
import scipy.linalg

import bempp_cl.api as bempp


def read_obj(path):
    verts, tris = [], []
    with open(path) as fh:
        for line in fh:
            p = line.split()
            if not p:
                continue
            if p[0] == "v":
                verts.append([float(x) for x in p[1:4]])
            elif p[0] == "f":
                idx = [int(x.split("/")[0]) - 1 for x in p[1:]]
                if len(idx) != 3:
                    raise ValueError("triangles only")
                tris.append(idx)
    return np.array(verts, dtype=np.float64), np.array(tris, dtype=np.uint32)


def solve(vertices, elements, rho=1.0):
    c0 = time.process_time()
    t0 = time.perf_counter()
    grid = bempp.Grid(vertices.T.copy(), elements.T.copy())
    space = bempp.function_space(grid, "P", 1, include_boundary_dofs=False)
    op = bempp.operators.boundary.laplace.hypersingular(
        space, space, space, assembler="dense", device_interface="numba", precision="double"
    )
    t1 = time.perf_counter()
    A = op.weak_form().A
    t2 = time.perf_counter()
    # f_i = int (n.e_x) phi_i dS on the flat triangles: n_x(T) |T| / 3 per vertex dof.
    v = vertices[elements.astype(np.int64)]
    cr = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    area = 0.5 * np.linalg.norm(cr, axis=1)
    nx = cr[:, 0] / (2.0 * area)
    l2g = space.local2global
    mult = space.local_multipliers
    f = np.zeros(space.global_dof_count)
    np.add.at(f, l2g.ravel(), (mult * (nx * area / 3.0)[:, None]).ravel())
    # Maue form as stated: W mu = -f.
    assert np.all(np.diag(A) > 0.0)
    c = scipy.linalg.cho_factor(A, lower=False, check_finite=False)
    mu = scipy.linalg.cho_solve(c, -f, check_finite=False)
    raw = rho * float(f @ mu)  # = rho int mu n_x dS (negative: W is positive definite)
    t3 = time.perf_counter()
    c3 = time.process_time()
    return dict(
        cpu=c3 - c0,
        l11=-raw,
        raw=raw,
        tris=len(elements),
        dofs=space.global_dof_count,
        t_total=t3 - t0,
        t_setup=t1 - t0,
        t_assembly=t2 - t1,
        t_solve=t3 - t2,
    )


def main(argv):
    exact = 8.0 / 3.0
    warm = None
    reps = 1
    meshes = []
    i = 0
    while i < len(argv):
        if argv[i] == "--exact":
            exact = float(argv[i + 1])
            i += 2
        elif argv[i] == "--reps":
            reps = int(argv[i + 1])
            i += 2
        elif argv[i] == "--warmup":
            warm = argv[i + 1]
            i += 2
        else:
            meshes.append(argv[i])
            i += 1
    warm = warm or meshes[0]
    vw, ew = read_obj(warm)
    t = time.perf_counter()
    r = solve(vw, ew)
    print(f"WARMUP {os.path.basename(warm)} tris {r['tris']} l11 {r['l11']:.6f} "
          f"first-run wall {time.perf_counter() - t:.2f} s (incl. JIT)", flush=True)
    for m in meshes:
        vv, ee = read_obj(m)
        runs = [solve(vv, ee) for _ in range(reps)]
        r = min(runs, key=lambda x: x["t_total"])
        walls = ",".join("%.2f" % x["t_total"] for x in runs)
        err = 100.0 * (r["l11"] / exact - 1.0)
        print(
            f"BEMPP {os.path.basename(m)} tris {r['tris']} dofs {r['dofs']} l11 {r['l11']:.6f} "
            f"raw_int_mu_nx {r['raw']:.6f} err_pct {err:+.3f} t_total {r['t_total']:.2f} "
            f"t_assembly {r['t_assembly']:.2f} t_solve {r['t_solve']:.3f} t_setup {r['t_setup']:.2f} "
            f"cpu {r['cpu']:.2f} reps {reps} all_walls {walls} "
            f"load1 {os.getloadavg()[0]:.2f}",
            flush=True,
        )


if __name__ == "__main__":
    main(sys.argv[1:])
