#!/usr/bin/env python3
"""What dominates a learn-auto model's held-out slip X error (docs/slip.md §7, "mars-yard: what the
baseline's error is made of"). For each seed set it reads one MODELDIR per supervision (as
compare_supervision.sh names them) and splits the squared error of
  - the per-example predictions (example_predictions.csv: seen from afar, slope on arrival) and
  - the replay's scored predictions (replay-*/slip_predictions.csv: slope along the heading seen)
(and, on the pairs replay could also ask at the heading driven on arrival, the same evidence asked
at that heading: what the heading seen from afar costs) into the share of the sum of squares (and the count) of held-out predictions that are
  stuck      true slip X >= 50 % (the sigmoid's upper half: a stall on a steep slope)
  unseen     of a true class with no training example at all
  outside    of a class that trained, at a pitch more than 2 deg outside that class's training
             pitch range (the curve is then held at its edge: extrapolation)
(a prediction can be in several). It also fits, from the truth alone (examples.csv's pitch, slip and
true class; learn-auto's basis and ridge, as terrain_oracle.py), one curve for every terrain and one
per true class (a class absent from training falls back on the single curve) and scores them on the
same held-out examples: what knowing the terrain perfectly could be worth on this set.
Usage: slip_error_budget.py OUT SCENARIO "TRAIN,TRAIN/TEST ..." [SUPERVISIONS]  (default "labels";
       a supervision may name another OUT as OTHER_OUT:sup, as common_examples.py).
       slip_error_budget.py --truth STREAMS_ROOT SCENARIO "TRAIN,TRAIN/TEST ..."  (streams at
       ROOT/SCENARIO-SEED, `slipnav simulate --no-images` is enough): the truth-only part from
       truth/steps.csv (the first valid step into each new 0.4 m cell, as terrain_oracle.py), plus the
       noise floor: the measured slip against the simulator's own noise-free slip of that step."""
import csv
import glob
import math
import sys

from terrain_oracle import fit, load, predict


def model_dir(out, scenario, seed_set, sup, method='gmm'):
    if ':' in sup:
        out, sup = sup.split(':')
    return '%s/%s-%s-%s-%s' % (out, scenario, seed_set.replace(',', '-').replace('/', '_'), method, sup)


def truth_examples(d):
    train, test = [], []
    for r in csv.DictReader(open(d + '/examples.csv')):
        (train if r['split'] == 'train' else test).append((int(r['true_class']), float(r['pitch_deg']),
                                                           float(r['slip_x_pct'])))
    return train, test


def spans(train):
    out = {}
    for c, y, _ in train:
        lo, hi = out.get(c, (y, y))
        out[c] = (min(lo, y), max(hi, y))
    return out


def tags(cls, pitch, slip, span):
    t = set()
    if slip >= 50:
        t.add('stuck')
    if cls not in span:
        t.add('unseen')
    elif pitch < span[cls][0] - 2 or pitch > span[cls][1] + 2:
        t.add('outside')
    return t


def budget(errors):
    """errors: [(error, tags)] -> 'rmse (n) | stuck s% of SSE (n) | ...'"""
    sse = sum(e * e for e, _ in errors)
    line = '%.2f (%d)' % (math.sqrt(sse / len(errors)) if errors else float('nan'), len(errors))
    for tag in ('stuck', 'unseen', 'outside'):
        part = [e for e, t in errors if tag in t]
        line += ' %s %.0f%% (%d)' % (tag, 100.0 * sum(e * e for e in part) / sse if sse > 0 else 0.0, len(part))
    rest = [e for e, t in errors if not t]
    line += ' rest-rmse %.2f (%d)' % (math.sqrt(sum(e * e for e in rest) / len(rest)) if rest else float('nan'), len(rest))
    return line


def report(rows, pooled):
    for name, errs in rows:
        print('  %-26s %s' % (name, budget(errs)))
        pooled.setdefault(name, []).extend(errs)


def report_pooled(pooled):
    print('pooled:')
    for name, errs in pooled.items():
        print('  %-26s %s' % (name, budget(errs)))


def truth_main(root, scenario, sets):
    pooled = {}
    for seed_set in sets:
        train_seeds, test_seeds = seed_set.split('/')
        train = sum((load('%s/%s-%s' % (root, scenario, s), model_slip=True) for s in train_seeds.split(',')), [])
        test = sum((load('%s/%s-%s' % (root, scenario, s), model_slip=True) for s in test_seeds.split(',')), [])
        span = spans([(c, y, z) for c, y, z, _ in train])
        one = fit([(y, z) for _, y, z, _ in train])
        per = {c: fit([(y, z) for k, y, z, _ in train if k == c]) for c in span}
        rows = [('one curve', [(predict(one, y) - z, tags(c, y, z, span)) for c, y, z, _ in test]),
                ('true-class curves', [(predict(per.get(c, one), y) - z, tags(c, y, z, span)) for c, y, z, _ in test]),
                ('noise floor', [(m - z, tags(c, y, z, span)) for c, y, z, m in test])]
        counts = {c: sum(1 for k, *_ in train if k == c) for c in sorted(span)}
        print('%s train %d test %d; train per class %s; test unseen %d; test slip >= 50 %%: %d' % (
            seed_set, len(train), len(test), counts, sum(1 for c, *_ in test if c not in span),
            sum(1 for _, _, z, _ in test if z >= 50)))
        report(rows, pooled)
    report_pooled(pooled)


def main():
    if sys.argv[1] == '--truth':
        truth_main(sys.argv[2], sys.argv[3], sys.argv[4].split())
        return
    out, scenario, sets = sys.argv[1], sys.argv[2], sys.argv[3].split()
    sups = (sys.argv[4] if len(sys.argv) > 4 else 'labels').split()
    pooled = {}
    for seed_set in sets:
        d0 = model_dir(out, scenario, seed_set, sups[0])
        train, test = truth_examples(d0)
        span = spans(train)
        one = fit([(y, z) for _, y, z in train])
        per = {c: fit([(y, z) for k, y, z in train if k == c]) for c in span}
        oracle_one = [(predict(one, y) - z, tags(c, y, z, span)) for c, y, z in test]
        oracle_cls = [(predict(per.get(c, one), y) - z, tags(c, y, z, span)) for c, y, z in test]
        counts = {c: sum(1 for k, _, _ in train if k == c) for c in span}
        print('%s train %d test %d; train per class %s; test classes unseen in training %d' % (
            seed_set, len(train), len(test), counts, sum(1 for c, _, _ in test if c not in span)))
        rows = [('truth: one curve', oracle_one), ('truth: true-class curves', oracle_cls)]
        for sup in sups:
            d = model_dir(out, scenario, seed_set, sup)
            ex = []
            for r, (c, y, z) in zip(csv.DictReader(open(d + '/example_predictions.csv')), test):
                if r['predicted_slip_x_pct']:
                    ex.append((float(r['predicted_slip_x_pct']) - z, tags(c, y, z, span)))
            rows.append((sup + ' per example', ex))
            # Replay: the true class of the cell from the held-out stream's truth (the class of the
            # first step into it; replay's own true_class column names only the classifier's classes).
            rp, seen, driven = [], [], []
            for f in sorted(glob.glob(d + '/replay-*/slip_predictions.csv')):
                cls = cell_classes('%s/streams/%s' % (out, f.split('/replay-')[1].split('/')[0]))
                for r in csv.DictReader(open(f)):
                    if r['known'] != '1' or not r['true_slip_x_pct']:
                        continue
                    c = cls.get(cell_of(float(r['cell_x_m']), float(r['cell_y_m'])), -1)
                    z = float(r['true_slip_x_pct'])
                    rp.append((float(r['pred_slip_x_pct']) - z, tags(c, float(r['pitch_deg']), z, span)))
                    if r['driven_slip_x_pct']:
                        seen.append(rp[-1])
                        driven.append((float(r['driven_slip_x_pct']) - z, rp[-1][1]))
            rows.append((sup + ' replay', rp))
            rows.append((sup + ' replay, driven pairs', seen))
            rows.append((sup + ' replay at driven heading', driven))
        report(rows, pooled)
    report_pooled(pooled)


def cell_of(x, y):
    return math.floor(x / 0.4), math.floor(y / 0.4)


def cell_classes(stream):
    """0.4 m cell -> true class of the first step into it."""
    out = {}
    for r in csv.DictReader(open(stream + '/truth/steps.csv')):
        out.setdefault(cell_of(float(r['x_m']), float(r['y_m'])), int(r['class']))
    return out


if __name__ == '__main__':
    main()
