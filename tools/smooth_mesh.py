#!/usr/bin/env python3
"""Taubin-smooths a triangle mesh (OFF in, OFF out): removes detail finer than a few edge lengths while
keeping the shape and its size (lambda/mu steps, Taubin 1995). Used by the speed/accuracy report to show
what limits the gouraud/phong ratio on scanned meshes: the same mesh with its fine detail removed.

usage: tools/smooth_mesh.py IN.off OUT.off [--iterations 30] [--lam 0.5] [--mu -0.53]
"""
import argparse
import sys

import numpy as np


def read_off(path):
    with open(path) as f:
        tokens = [t for line in f for t in line.split('#')[0].split()]
    if not tokens or not tokens[0].upper().endswith('OFF'):
        sys.exit(f'{path}: not an OFF file (expected "OFF" first)')
    nv, nf = int(tokens[1]), int(tokens[2])
    at = 4
    vertices = np.array(tokens[at:at + 3 * nv], dtype=float).reshape(nv, 3)
    at += 3 * nv
    faces = []
    for _ in range(nf):
        n = int(tokens[at])
        idx = [int(t) for t in tokens[at + 1:at + 1 + n]]
        at += 1 + n
        faces.extend([idx[0], idx[i], idx[i + 1]] for i in range(1, n - 1))  # fan-triangulate
    return vertices, np.array(faces, dtype=np.int64)


def write_off(path, vertices, faces):
    with open(path + '.partial', 'w') as f:
        f.write(f'OFF\n{len(vertices)} {len(faces)} 0\n')
        np.savetxt(f, vertices, fmt='%.9g')
        np.savetxt(f, np.hstack([np.full((len(faces), 1), 3), faces]), fmt='%d')
    import os
    os.replace(path + '.partial', path)


def neighbour_edges(faces):
    """Each undirected mesh edge once in each direction."""
    edges = np.vstack([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    return np.vstack([edges, edges[:, ::-1]])


def umbrella(vertices, edges, count):
    """The mean of each vertex's neighbours minus the vertex (uniform weights)."""
    n = len(vertices)
    mean = np.stack([np.bincount(edges[:, 0], weights=vertices[edges[:, 1], a], minlength=n) for a in range(3)], 1)
    return mean / count[:, None] - vertices


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('input')
    p.add_argument('output')
    p.add_argument('--iterations', type=int, default=30)
    p.add_argument('--lam', type=float, default=0.5)
    p.add_argument('--mu', type=float, default=-0.53)
    a = p.parse_args()
    v, f = read_off(a.input)
    edges = neighbour_edges(f)
    count = np.maximum(np.bincount(edges[:, 0], minlength=len(v)), 1).astype(float)
    for _ in range(a.iterations):
        v = v + a.lam * umbrella(v, edges, count)
        v = v + a.mu * umbrella(v, edges, count)
    write_off(a.output, v, f)
    print(f'{a.output}: {len(v)} vertices, {len(f)} triangles, {a.iterations} Taubin iterations')


if __name__ == '__main__':
    main()
