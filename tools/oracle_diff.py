#!/usr/bin/env python3
"""Differential test of `vesaray render` against the original listing.

Generates random scenes (every 256-colour mode, 0-10 lights, spheres and
planes in every orientation, material values, MaxRef 0-3, shadows off per
object, feature switches off, grey mode, Spread and Search values), renders
each with the reference program built from the article's listing
(`shared/oracle`, one build per feature set) and with `vesaray render`, and
compares the TGA, VRAM and DAC files and the printed line byte for byte.

Usage: tools/oracle_diff.py [--count N] [--seed S] [--bin PATH] [--f64]
       [--objects N] [--keep DIR] [SCENE.toml ...]
Needs ../shared/oracle (not part of CI: a developer's tool).
"""
import argparse, os, random, subprocess, sys, tempfile, shutil

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
ORACLE = os.path.join(ROOT, '..', 'shared', 'oracle')
FEATURES = ['diffuse', 'specular', 'shadow', 'reflections']
MODES = [0x100, 0x101, 0x103, 0x105, 0x107]


def oracle_for(features, f64, cache):
    undef = ','.join(f.capitalize() for f in FEATURES if f not in features)
    key = (undef, f64)
    if key not in cache:
        d = os.path.join(tempfile.gettempdir(), 'vesaray-oracles', ('f64-' if f64 else 'f32-') + (undef or 'all'))
        exe = os.path.join(d, 'rayoracle')
        if not os.path.exists(exe):
            env = dict(os.environ, ORACLE_UNDEF=undef)
            if f64:
                env['ORACLE_F64'] = '1'
            subprocess.check_call([sys.executable, os.path.join(ORACLE, 'build.py'), d], env=env)
        cache[key] = exe
    return cache[key]


def num(rng, lo, hi, integer_chance=0.5):
    v = rng.uniform(lo, hi)
    return str(int(v)) if rng.random() < integer_chance else repr(round(v, rng.choice([1, 2, 3, 6])))


def triple(rng, lo, hi):
    return '[' + ', '.join(num(rng, lo, hi) for _ in range(3)) + ']'


def random_scene(rng, max_objects=7):
    mode = rng.choice(MODES + [0x100] * 6)
    w, h = {0x100: (640, 400), 0x101: (640, 480), 0x103: (800, 600), 0x105: (1024, 768), 0x107: (1280, 1024)}[mode]
    feats = [f for f in FEATURES if rng.random() < 0.85]
    if rng.random() < 0.1:
        feats = []
    lines = []
    cam = [rng.uniform(0, w), rng.uniform(-600, -20), rng.uniform(0, h)]
    lines.append('camera = [%s, %s, %s]' % tuple(repr(round(c, rng.choice([0, 1, 3]))) for c in cam))
    lines.append('ambient = %s' % triple(rng, 0, 80))
    lines.append('[render]')
    lines.append('mode = %#x' % mode)
    lines.append('bw = %s' % ('true' if rng.random() < 0.2 else 'false'))
    lines.append('spread = %d' % rng.randint(0, 8))
    lines.append('search = %d' % rng.randint(0, 5))
    lines.append('features = [%s]' % ', '.join('"%s"' % f for f in feats))
    for _ in range(rng.choice([0, 1, 1, 2, 3, 5, 10])):
        lines.append('[[light]]')
        lines.append('position = [%s, %s, %s]' % (num(rng, -2000, 3000), num(rng, -2000, 1500), num(rng, -500, 2500)))
        lines.append('color = %s' % triple(rng, 0, 255))
    for _ in range(rng.randint(1, max_objects)):
        lines.append('[[object]]')
        # Planes are unbounded: few of them when there are many objects.
        if rng.random() < (0.65 if max_objects <= 7 else 1.0 - 3.0 / max_objects):
            # A sphere somewhere in view: a screen point pushed k times
            # further along its primary ray.
            sx, sz, k = rng.uniform(0, w), rng.uniform(0, h), rng.uniform(1.5, 25)
            c = [cam[0] + k * (sx - cam[0]), cam[1] + k * (-cam[1]), cam[2] + k * (sz - cam[2])]
            lines.append('kind = "sphere"')
            lines.append('center = [%s]' % ', '.join(repr(round(x, rng.choice([0, 2]))) for x in c))
            # Smaller spheres when there are many, so that they do not
            # fill the view.
            shrink = min(1.0, (7.0 / max_objects) ** 0.5)
            lines.append('radius = %s' % repr(round(k * -cam[1] * shrink * rng.uniform(0.05, 0.6), rng.choice([0, 1]))))
        else:
            lines.append('kind = "plane"')
            n = [rng.choice([0, 0, 1, -1, rng.uniform(-1, 1)]) for _ in range(3)]
            if not any(n):
                n[rng.randrange(3)] = 1
            lines.append('normal = [%s]' % ', '.join(repr(round(x, 4)) for x in n))
            lines.append('d = %s' % num(rng, -3000, 3000))
        lines.append('color = %s' % triple(rng, 0, 255))
        for k in ['rd', 'rs', 'rr']:
            if rng.random() < 0.8:
                lines.append('%s = %s' % (k, rng.choice(['0', '0.5', '0.9', '1', repr(round(rng.uniform(0, 1.2), 3))])))
        if rng.random() < 0.8:
            lines.append('max_ref = %d' % rng.randint(0, 3))
        if rng.random() < 0.3:
            lines.append('make_shadow = %s' % rng.choice(['true', 'false']))
    return '\n'.join(lines) + '\n', feats


def features_of(path):
    import tomllib
    with open(path, 'rb') as f:
        s = tomllib.load(f)
    return s.get('render', {}).get('features', FEATURES)


def compare(scene_path, feats, args, cache, work):
    txt = os.path.join(work, 'scene.txt')
    with open(txt, 'w') as f:
        subprocess.check_call([sys.executable, os.path.join(ORACLE, 'toml2scene.py'), scene_path], stdout=f, stderr=subprocess.DEVNULL)
    exe = oracle_for(feats, args.f64, cache)
    o = {k: os.path.join(work, 'o.' + k) for k in ['tga', 'vram', 'dac']}
    env = dict(os.environ, ORACLE_VRAM=o['vram'], ORACLE_DAC=o['dac'])
    out_o = subprocess.run([exe, txt, o['tga']], env=env, capture_output=True, text=True).stdout
    p = {k: os.path.join(work, 'p.' + k) for k in ['tga', 'vram', 'dac']}
    cmd = [args.bin, 'render', scene_path, '--tga', p['tga'], '--vram', p['vram'], '--dac', p['dac']] + args.extra.split()
    if args.f64:
        cmd += ['--precision', 'f64']
    r = subprocess.run(cmd, capture_output=True, text=True)
    bad = []
    if r.returncode != 0:
        bad.append('exit %d: %s' % (r.returncode, r.stderr.strip()))
    if r.stdout != out_o:
        bad.append('printed %r, original %r' % (r.stdout, out_o))
    for k in ['tga', 'vram', 'dac']:
        if not os.path.exists(p[k]) or open(p[k], 'rb').read() != open(o[k], 'rb').read():
            bad.append(k + ' differs')
    return bad, out_o.strip()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--count', type=int, default=50)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--bin', default=os.path.join(ROOT, 'target', 'release', 'vesaray'))
    ap.add_argument('--f64', action='store_true', help='compare --precision f64 with the f64 build')
    ap.add_argument('--keep', help='directory to keep failing scenes in')
    ap.add_argument('--extra', default='', help='extra arguments for vesaray render, one string (e.g. "--granularity 4")')
    ap.add_argument('--objects', type=int, default=7,
                    help='most objects per random scene (from 104 spheres on, 64 with --f64, the BVH, pencils and their fallbacks are used)')
    ap.add_argument('scenes', nargs='*')
    args = ap.parse_args()
    cache = {}
    work = tempfile.mkdtemp(prefix='vesaray-diff-')
    failures = 0
    jobs = [(s, None) for s in args.scenes] or [(None, args.seed + i) for i in range(args.count)]
    for path, seed in jobs:
        if path is None:
            text, feats = random_scene(random.Random(seed), args.objects)
            path = os.path.join(work, 'scene-%d.toml' % seed)
            with open(path, 'w') as f:
                f.write(text)
        else:
            feats = features_of(path)
        bad, line = compare(path, feats, args, cache, work)
        name = os.path.basename(path)
        if bad:
            failures += 1
            print('FAIL %s: %s' % (name, '; '.join(bad)))
            if args.keep:
                os.makedirs(args.keep, exist_ok=True)
                shutil.copy(path, args.keep)
        else:
            print('ok   %s (%s)' % (name, line))
    shutil.rmtree(work)
    print('%d of %d scenes differ' % (failures, len(jobs)))
    sys.exit(1 if failures else 0)


if __name__ == '__main__':
    main()
