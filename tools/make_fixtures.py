#!/usr/bin/env python3
"""Produce the fixtures of fixtures/scenes/ with the reference program.

For each fixtures/scenes/NAME.toml this runs the original listing (built
from ../shared/oracle, with RAY.H's switches and A/A0 as the scene asks)
and stores NAME.vram, NAME.dac, NAME.out (what it printed) and, for modes
up to 800x600, NAME.tga. The fixtures are produced once, reviewed, and
committed; tests compare `vesaray`'s bytes with them.

Usage: tools/make_fixtures.py [NAME ...]
"""
import os, re, subprocess, sys, tomllib, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
ORACLE = os.path.join(ROOT, '..', 'shared', 'oracle')
SCENES = os.path.join(ROOT, 'fixtures', 'scenes')
FEATURES = ['diffuse', 'specular', 'shadow', 'reflections']


def build(undef, a, a0):
    d = os.path.join(tempfile.gettempdir(), 'vesaray-fixture-oracles', '%s-A%d-A0%d' % (undef or 'all', a, a0))
    exe = os.path.join(d, 'rayoracle')
    if os.path.exists(exe):
        return exe
    subprocess.check_call([sys.executable, os.path.join(ORACLE, 'build.py'), d], env=dict(os.environ, ORACLE_UNDEF=undef))
    if (a, a0) != (63, 10):
        # A and A0 are constants of RAY.H: rebuild with the scene's values.
        ray_h = os.path.join(d, 'ray.h')
        text = open(ray_h).read()
        text = re.sub(r'const int A=\d+;', 'const int A=%d;' % a, text)
        text = re.sub(r'const int A0=\d+;', 'const int A0=%d;' % a0, text)
        open(ray_h, 'w').write(text)
        subprocess.check_call(['g++', '-O2', '-ffp-contract=off', '-fno-fast-math', '-w', '-fpermissive', '-I', d, '-I', ORACLE,
                               os.path.join(d, 'rayobj.cpp'), os.path.join(ORACLE, 'stubs.cpp'), os.path.join(ORACLE, 'driver.cpp'), '-o', exe])
    return exe


def main():
    names = sys.argv[1:] or sorted(f[:-5] for f in os.listdir(SCENES) if f.endswith('.toml'))
    for name in names:
        path = os.path.join(SCENES, name + '.toml')
        scene = tomllib.load(open(path, 'rb'))
        r = scene.get('render', {})
        feats = r.get('features', FEATURES)
        undef = ','.join(f.capitalize() for f in FEATURES if f not in feats)
        exe = build(undef, r.get('palette_size', 63), r.get('visibility', 10))
        txt = os.path.join(tempfile.gettempdir(), name + '.txt')
        with open(txt, 'w') as f:
            subprocess.check_call([sys.executable, os.path.join(ORACLE, 'toml2scene.py'), path], stdout=f, stderr=subprocess.DEVNULL)
        out = lambda ext: os.path.join(SCENES, name + '.' + ext)
        tga = out('tga') if r.get('mode', 0x101) <= 0x103 else os.path.join(tempfile.gettempdir(), name + '.tga')
        env = dict(os.environ, ORACLE_VRAM=out('vram'), ORACLE_DAC=out('dac'))
        printed = subprocess.run([exe, txt, tga], env=env, capture_output=True, text=True, check=True).stdout
        open(out('out'), 'w').write(printed)
        print(name, printed.strip())


if __name__ == '__main__':
    main()
