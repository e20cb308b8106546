#!/usr/bin/env python3
"""What knowing the terrain is worth on an auto-supervision scenario, from the simulator's truth alone
(no vision): docs/slip.md §7. For each seed set, slip X curves (learn-auto's basis and ridge: 1, y/10 and
sigmoids at 4, 10, 16 deg, width 3 deg, ridge 1; held at the learned pitch range's edge) are fitted on the
training streams' first step into each new 0.4 m cell, grouped four ways, and scored on the test streams':
  one curve      no terrain at all
  labels         the true classes
  vision-like    {soil} {gravel} {loose-sand + crusted-sand}: what vision alone can group at K = 3
  slip-like      {soil + gravel} {loose-sand} {crusted-sand}: what the slip says at K = 3
It also counts the test examples whose pitch lies more than 2 deg outside their own class's training
pitch range (the curve is then held at its edge: extrapolation) and the overlap of the two sands'
training pitch ranges. Class ids as the auto-supervision scenario: 0 soil, 1 loose-sand,
2 crusted-sand, 3 gravel.
Usage: terrain_oracle.py STREAMS_ROOT SCENARIO "TRAIN,TRAIN/TEST ..."   (streams at ROOT/SCENARIO-SEED;
`slipnav simulate --no-images` is enough)."""
import csv
import math
import sys


def basis(y):
    s = lambda t: 1.0 / (1.0 + math.exp(-t))
    return [1.0, y / 10.0] + [s((y - c) / 3.0) for c in (4, 10, 16)]


def solve(a, b):
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(n):
            if r != i:
                f = m[r][i] / m[i][i]
                for c in range(i, n + 1):
                    m[r][c] -= f * m[i][c]
    return [m[i][n] / m[i][i] for i in range(n)]


def fit(points):
    a = [[0.0] * 5 for _ in range(5)]
    b = [0.0] * 5
    for y, z in points:
        v = basis(y)
        for i in range(5):
            b[i] += v[i] * z
            for j in range(5):
                a[i][j] += v[i] * v[j]
    for k in range(1, 5):
        a[k][k] += 1.0
    a[0][0] += 1e-9
    return solve(a, b), min(y for y, _ in points), max(y for y, _ in points)


def predict(model, y):
    theta, lo, hi = model
    return sum(t * v for t, v in zip(theta, basis(min(max(y, lo), hi))))


def load(stream, model_slip=False):
    """(class, pitch deg, slip X %) of the first valid step into each new cell; with model_slip also the
    simulator's noise-free slip X of that step."""
    out, previous = [], None
    for r in csv.DictReader(open(stream + '/truth/steps.csv')):
        cell = (math.floor(float(r['x_m']) / 0.4), math.floor(float(r['y_m']) / 0.4))
        new, previous = cell != previous, cell
        if r['valid'] == '1' and new:
            e = (int(r['class']), math.degrees(float(r['pitch_rad'])), float(r['slip_x_pct']))
            out.append(e + (float(r['model_slip_x_pct']),) if model_slip else e)
    return out


GROUPS = {'one curve': lambda c: 0, 'labels': lambda c: c,
          'vision-like': lambda c: {0: 0, 3: 1, 1: 2, 2: 2}[c], 'slip-like': lambda c: {0: 0, 3: 0, 1: 1, 2: 2}[c]}


def main():
    root, scenario, sets = sys.argv[1], sys.argv[2], sys.argv[3].split()
    pooled = {g: [] for g in GROUPS}
    outside = total = 0
    overlaps = []
    for seed_set in sets:
        train_seeds, test_seeds = seed_set.split('/')
        train = sum((load('%s/%s-%s' % (root, scenario, s)) for s in train_seeds.split(',')), [])
        test = sum((load('%s/%s-%s' % (root, scenario, s)) for s in test_seeds.split(',')), [])
        span = {c: (min(y for k, y, _ in train if k == c), max(y for k, y, _ in train if k == c))
                for c in set(c for c, _, _ in train)}
        for c, y, _ in test:
            total += 1
            outside += c not in span or y < span[c][0] - 2 or y > span[c][1] + 2
        if 1 in span and 2 in span:
            overlaps.append(max(0.0, min(span[1][1], span[2][1]) - max(span[1][0], span[2][0])))
        line = '%s train %d test %d:' % (seed_set, len(train), len(test))
        for name, group in GROUPS.items():
            models = {k: fit([(y, z) for c, y, z in train if group(c) == k]) for k in set(group(c) for c, _, _ in train)}
            err = [predict(models[group(c)], y) - z for c, y, z in test if group(c) in models]
            pooled[name] += err
            line += ' %s %.2f' % (name, math.sqrt(sum(e * e for e in err) / len(err)))
        print(line)
    print('pooled:' + ''.join(' %s %.2f' % (n, math.sqrt(sum(e * e for e in v) / len(v))) for n, v in pooled.items()))
    print('test examples outside their class\'s training pitch range (+-2 deg): %d of %d (%.0f %%); '
          'sands\' training pitch ranges overlap by %.1f deg on average' %
          (outside, total, 100.0 * outside / total, sum(overlaps) / max(1, len(overlaps))))


if __name__ == '__main__':
    main()
