#!/usr/bin/env python3
"""Seeded generator of many-sphere scenes (the format of scenes/many-*.toml).

Spheres spread over the view of scenes/many-1024.toml (x -1500..2150,
y 900..6000, z -1200..680, radius 20..200, scaled by sqrt(1024/N) for other
counts), the floor plane z = -1500, the light of Figure 1 and, with
--lights L, L-1 more lights at random places around the spheres; --far adds
one sphere of radius 1 at y = 1e9 (the scene of issue 11, item 11), --huge
one of radius 1e6 under the floor, --far-half moves every other sphere 1e9
away (two clusters).

Usage: tools/gen_scene.py --spheres N [--lights L] [--far] [--huge] [--far-half]
                          [--seed S] > scene.toml
"""
import argparse
import random


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--spheres', type=int, required=True)
    ap.add_argument('--lights', type=int, default=1)
    ap.add_argument('--far', action='store_true', help='one sphere of radius 1 at y = 1e9')
    ap.add_argument('--huge', action='store_true', help='one sphere of radius 1e6 under the floor')
    ap.add_argument('--far-half', action='store_true',
                    help='move every other sphere 1e9 along y (two clusters)')
    ap.add_argument('--seed', type=int, default=11)
    ap.add_argument('--mode', default='0x101')
    a = ap.parse_args()
    rng = random.Random(a.seed)
    out = ['camera = [320.0, -150.0, 240.0]', 'ambient = [40, 40, 40]', '',
           '[render]', 'mode = %s' % a.mode, 'bw = false', 'spread = 7', 'search = 3', '']
    lights = [([700.0, -400.0, 800.0], [200, 200, 200])]
    for _ in range(a.lights - 1):
        p = [rng.uniform(-2000, 2700), rng.uniform(-1000, 3000), rng.uniform(700, 2500)]
        lights.append((p, [rng.randrange(40, 120) for _ in range(3)]))
    for p, c in lights:
        out += ['[[light]]', 'position = [%r, %r, %r]' % tuple(p), 'color = [%d, %d, %d]' % tuple(c), '']
    scale = (1024.0 / max(a.spheres, 1)) ** 0.5
    spheres = []
    for _ in range(a.spheres):
        c = [rng.uniform(-1500, 2150), rng.uniform(900, 6000), rng.uniform(-1200, 680)]
        r = rng.uniform(20, 200) * scale
        spheres.append((c, r, [float(rng.randrange(256)) for _ in range(3)]))
    if a.far:
        at = random.Random(a.seed + 1).randrange(len(spheres) + 1)
        spheres.insert(at, ([320.0, 1e9, 240.0], 1.0, [255.0, 255.0, 255.0]))
    if a.huge:
        at = random.Random(a.seed + 2).randrange(len(spheres) + 1)
        spheres.insert(at, ([320.0, 3000.0, -1e6 - 1500.0], 1e6, [200.0, 200.0, 200.0]))
    if a.far_half:
        spheres = [([c[0], c[1] + 1e9, c[2]] if k % 2 else c, r, col)
                   for k, (c, r, col) in enumerate(spheres)]
    for c, r, col in spheres:
        out += ['[[object]]', 'kind = "sphere"', 'center = [%r, %r, %r]' % tuple(c),
                'radius = %r' % r, 'color = [%r, %r, %r]' % tuple(col), 'rd = 0.9', 'rs = 0.6',
                'rr = 0.5', 'max_ref = 1', 'make_shadow = true', '']
    out += ['[[object]]', 'kind = "plane"', 'normal = [0.0, 0.0, 1.0]', 'd = 1500.0',
            'color = [0.0, 200.0, 0.0]', 'rd = 0.9', 'rs = 0.9', 'rr = 0.9', 'max_ref = 1',
            'make_shadow = true', '']
    print('\n'.join(out), end='')


if __name__ == '__main__':
    main()
