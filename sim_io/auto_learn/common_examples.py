#!/usr/bin/env python3
"""Like-for-like held-out figures of compare_supervision.sh's models (docs/slip.md §7): each model
answers only the held-out examples within its components' slopes, so its per-example RMSE is over
its own subset. This scores none / slip / labels on the examples all three answer ("common"),
from each MODELDIR's example_predictions.csv, and prints per seed set and pooled over the sets:
own RMSE (answered), common RMSE, held-out terrain agreement, replay RMSE (pairs).
Usage: common_examples.py OUT SCENARIO "TRAIN,TRAIN/TEST ..." [METHOD] [SUPERVISIONS]
       (OUT as given to compare_supervision.sh; METHOD gmm; SUPERVISIONS "none slip labels";
       a supervision may name another OUT as OTHER_OUT:sup, e.g. a run with other learn-auto arguments)."""
import csv
import json
import math
import sys


def rmse(v):
    return math.sqrt(sum(e * e for e in v) / len(v)) if v else float('nan')


def load(out, scenario, seed_set, method, sup):
    if ':' in sup:
        out, sup = sup.split(':')
    d = '%s/%s-%s-%s-%s' % (out, scenario, seed_set.replace(',', '-').replace('/', '_'), method, sup)
    rows = list(csv.DictReader(open(d + '/example_predictions.csv')))
    pairs = [(float(r['slip_x_pct']), float(r['predicted_slip_x_pct']) if r['predicted_slip_x_pct'] else None)
             for r in rows]
    return pairs, json.load(open(d + '/metrics.json'))


def main():
    out, scenario, sets = sys.argv[1], sys.argv[2], sys.argv[3].split()
    method = sys.argv[4] if len(sys.argv) > 4 else 'gmm'
    sups = (sys.argv[5] if len(sys.argv) > 5 else 'none slip labels').split()
    pooled = {s: [] for s in sups}
    agree = {s: [] for s in sups}
    for seed_set in sets:
        data = {s: load(out, scenario, seed_set, method, s) for s in sups}
        n = len(data[sups[0]][0])
        common = [i for i in range(n) if all(data[s][0][i][1] is not None for s in sups)]
        line = '%s common %d/%d:' % (seed_set, len(common), n)
        for s in sups:
            p, j = data[s]
            own = [a - b for a, b in p if b is not None]
            com = [p[i][0] - p[i][1] for i in common]
            pooled[s] += com
            agree[s].append(j['terrain_agreement'])
            replay = j.get('slip_x_rmse_pct')
            line += ' | %s own %.2f (%d) common %.2f agree %.3f replay %s (%s)' % (
                s, rmse(own), len(own), rmse(com), j['terrain_agreement'],
                'null' if replay is None else '%.2f' % replay, j.get('slip_pairs'))
        print(line)
    print('pooled common:' + ''.join(' | %s %.2f agree %.3f' % (s, rmse(pooled[s]), sum(agree[s]) / len(agree[s]))
                                      for s in sups))


if __name__ == '__main__':
    main()
