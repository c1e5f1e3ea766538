#!/usr/bin/env python3
"""Per traced Hang Mug episode (gendp collect/eval --traces): was the mug hung turned a
half-turn about the vertical (its handle axis, mug +y, along world +x where the tree's branch
runs along -x), and did it succeed. Prints the failures and the counts per way round.

    python3 turned_hangs.py DIR [DIR ...]    # run from the repository root
"""
import csv,glob,math,sys,os
sys.path.insert(0, 'scripts')
from hang_mug_releases import rotate
for d in sys.argv[1:]:
    stats={}
    for f in sorted(glob.glob(d+'/traces/episode_*.csv')):
        rows=list(csv.DictReader(open(f)))
        rows=[{k:float(v) for k,v in r.items()} for r in rows]
        # at the highest mug z while gripper closed: take the step with max object_z
        r=max(rows,key=lambda r:r['object_z'] if r['gripper_width']<0.03 else -1)
        q=tuple(r['object_q'+c] for c in 'xyzw')
        y=rotate(q,(0,1,0))
        flipped = y[0] > 0   # branch along world -x (tree yaw pi)
        succ=rows[-1]['success']>0.5
        s=stats.setdefault(flipped,[0,0]); s[0]+=succ; s[1]+=1
        if not succ: print(os.path.basename(f), 'flipped' if flipped else 'normal', 'y=(%.2f,%.2f,%.2f)'%y)
    print(d, {('flipped' if k else 'normal'):v for k,v in stats.items()})
