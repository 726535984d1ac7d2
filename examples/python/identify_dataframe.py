"""Identification from a pandas DataFrame: one of the shipped Husky logs,
read with pandas (a log of one's own would come the same way), then fitted
as asmc identify fits a file.

    python3 examples/python/identify_dataframe.py
"""

import os

import pandas as pd

import asmc

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, "..", "..")
frame = pd.read_csv(os.path.join(root, "data", "borealtc-husky", "FLOORING", "pro_00.csv"))
params = asmc.identify(frame, config=os.path.join(root, "scenarios", "identify", "husky.yaml"))
print(f"{len(frame)} rows of {', '.join(frame.columns[:6])}, ...")
print("fitted parameters (value, standard error, whether the held-out fit determines it):")
for name, p in params["parameters"].items():
    if p.get("free"):
        sd = p.get("std_error")
        print(f"  {name:8s} {p['value']:10.4g} {p['unit']:8s} +- {sd if sd is None else format(sd, '.2g')}"
              f"{'' if p.get('determined', True) else '  (not determined)'}")
