"""The paper's published numbers, transcribed from ``shared/paper/*.tex`` (its tables by label).

Every time is in seconds, measured by the paper on "a Lenovo ThinkPad laptop equipped
with an Intel Core i7-10510U CPU @ 1.80GHz x 8 with 16GB RAM under Ubuntu 18.04
LTS", in MATLAB. Values are ``(mean, std)`` over 30 trials unless said otherwise.
"""

from __future__ import annotations

__all__ = [
    "PAPER_ASTAR",
    "PAPER_MACHINE",
    "PAPER_PARALLEL_SPEEDUP",
    "PAPER_TABLE1",
    "PAPER_TABLE1_STATS",
    "PAPER_TABLE2",
    "PAPER_TABLE3",
    "PAPER_TABLE4",
    "PAPER_TABLE5",
    "SWEEP_D",
    "SWEEP_NS",
]

PAPER_MACHINE = "Intel Core i7-10510U @ 1.80 GHz (4 cores), 16 GB, MATLAB"

#: Table ``tab:statistics``: scene -> [(cells per joint, ns, (iterations mean, std),
#: (segmentation mean, std), (total mean, std))], one entry per resolution row.
#: S1's printed middle and last y counts (36, 39) do not match its caption's 0.75 and
#: 0.5 unit steps; they are transcribed as printed (see ``bench.OUR_S1_GRIDS``).
PAPER_TABLE1_STATS: dict[str, list[tuple[tuple[int, ...], int, tuple[float, float], tuple[float, float],
                                         tuple[float, float]]]] = {
    "s1": [((34, 20, 36), 100, (11.76, 4.18), (0.00, 0.00), (2.71, 0.94)),
           ((45, 36, 48), 100, (17.10, 6.59), (0.00, 0.00), (4.19, 1.45)),
           ((67, 39, 72), 100, (28.33, 11.13), (0.01, 0.00), (5.19, 1.93))],
    "s2": [((36,) * 4, 100, (1.00, 0.00), (0.09, 0.00), (0.62, 0.06)),
           ((48,) * 4, 100, (1.00, 0.00), (0.31, 0.02), (0.89, 0.07)),
           ((72,) * 4, 100, (1.00, 0.00), (1.74, 0.10), (2.56, 0.12))],
    "s3": [((36,) * 4, 100, (1.47, 0.51), (0.06, 0.00), (24.52, 9.18)),
           ((48,) * 4, 100, (2.43, 0.62), (0.20, 0.01), (42.93, 12.42)),
           ((72,) * 4, 100, (3.57, 0.68), (1.11, 0.05), (107.27, 19.99))],
    "s4": [((36,) * 4, 100, (1.20, 0.48), (0.07, 0.00), (28.10, 12.87)),
           ((48,) * 4, 100, (2.20, 0.85), (0.21, 0.01), (56.31, 25.24)),
           ((72,) * 4, 100, (3.43, 1.16), (1.13, 0.02), (136.01, 49.23))],
    "s5": [((36,) * 5, 100, (1.00, 0.00), (4.43, 0.23), (5.67, 0.22)),
           ((48,) * 5, 100, (1.00, 0.00), (20.94, 1.10), (23.55, 0.97)),
           ((72,) * 5, 100, (1.00, 0.00), (224.46, 5.13), (255.82, 4.51))],
    "s6": [((36,) * 5, 100, (1.26, 0.45), (4.04, 0.22), (18.50, 7.38)),
           ((48,) * 5, 100, (1.83, 0.46), (15.82, 0.56), (60.92, 15.03)),
           ((72,) * 5, 300, (1.00, 0.00), (215.48, 31.35), (364.22, 24.57))],
}

#: Table ``tab:statistics`` as means only: scene -> [(cells, iterations, segmentation s, total s)].
PAPER_TABLE1: dict[str, list[tuple[tuple[int, ...], float, float, float]]] = {
    scene: [(cells, it[0], seg[0], tot[0]) for cells, _ns, it, seg, tot in rows]
    for scene, rows in PAPER_TABLE1_STATS.items()
}

#: The d values of Table ``tab:d_vary`` (ns = 100) and the ns values of Table ``tab:ns_vary`` (d = 5).
SWEEP_D = (0, 3, 5, 8, 15, 25)
SWEEP_NS = (50, 80, 100, 150, 200, 300, 400)

#: Table ``tab:d_vary``: scene -> cells per joint -> d -> (mean, std) total time.
#: The paper prints S4, 48^4, d = 3 as "58.86.34"; it is read as 58.86.
PAPER_TABLE2: dict[str, dict[int, dict[int, tuple[float, float]]]] = {
    "s3": {
        36: dict(zip(SWEEP_D, [(34.37, 13.20), (28.30, 6.88), (24.52, 9.18), (33.34, 8.80), (35.60, 15.61),
                               (47.38, 18.91)])),
        48: dict(zip(SWEEP_D, [(51.31, 13.39), (41.34, 16.14), (42.93, 12.42), (36.78, 9.65), (62.51, 24.14),
                               (65.91, 17.11)])),
        72: dict(zip(SWEEP_D, [(219.51, 26.75), (111.29, 20.76), (107.27, 19.99), (120.25, 25.37),
                               (123.83, 30.56), (149.25, 33.48)])),
    },
    "s4": {
        36: dict(zip(SWEEP_D, [(47.54, 14.52), (30.98, 13.79), (28.10, 12.87), (38.89, 15.33), (40.14, 13.95),
                               (48.72, 11.36)])),
        48: dict(zip(SWEEP_D, [(102.84, 47.90), (58.86, 19.88), (56.31, 25.24), (68.72, 27.68), (71.14, 38.36),
                               (90.57, 40.51)])),
        72: dict(zip(SWEEP_D, [(247.61, 103.49), (146.93, 47.25), (136.01, 49.23), (122.25, 53.18),
                               (131.17, 31.42), (149.83, 42.69)])),
    },
}

#: Table ``tab:ns_vary``: scene -> cells per joint -> ns -> (mean, std) total time.
PAPER_TABLE3: dict[str, dict[int, dict[int, tuple[float, float]]]] = {
    "s3": {
        36: dict(zip(SWEEP_NS, [(21.18, 6.03), (24.74, 8.02), (24.52, 9.18), (30.62, 12.61), (37.59, 14.00),
                                (49.06, 2.09), (69.63, 3.07)])),
        48: dict(zip(SWEEP_NS, [(34.16, 13.64), (36.10, 11.88), (42.93, 12.42), (38.92, 12.47), (43.99, 17.48),
                                (49.88, 10.83), (66.19, 1.79)])),
        72: dict(zip(SWEEP_NS, [(108.83, 23.10), (111.64, 29.98), (107.27, 19.99), (122.99, 21.87),
                                (123.70, 27.04), (133.83, 35.44), (145.61, 41.36)])),
    },
    "s4": {
        36: dict(zip(SWEEP_NS, [(27.97, 7.70), (29.69, 10.56), (28.10, 12.87), (34.09, 8.25), (49.17, 11.25),
                                (74.66, 2.79), (103.42, 5.14)])),
        48: dict(zip(SWEEP_NS, [(54.53, 26.22), (70.27, 41.06), (56.31, 25.24), (61.24, 20.17), (65.59, 30.64),
                                (96.08, 38.90), (106.97, 29.51)])),
        72: dict(zip(SWEEP_NS, [(127.87, 43.29), (122.83, 51.63), (136.01, 49.23), (132.97, 45.72),
                                (151.96, 50.85), (135.72, 50.87), (162.05, 54.81)])),
    },
}

#: Table ``tab:statistics2`` (ns = 100, d = 5, proven in the 3-D C-space of joints 1-3):
#: scene -> cells per joint -> (mean, std) total time.
PAPER_TABLE4: dict[str, dict[int, tuple[float, float]]] = {
    "s7": {36: (5.08, 2.03), 48: (8.02, 1.69), 72: (14.08, 2.71)},
    "s8": {36: (14.51, 4.57), 48: (20.10, 5.45), 72: (45.83, 23.81)},
}

#: Table ``tab:feasible``: feasible variant -> average RRT-Connect planning time (s).
#: The paper gives no feasible numbers for S7 and S8.
PAPER_TABLE5: dict[str, float] = {"s6_feasible": 2.69, "s3_feasible": 39.51, "s4_feasible": 119.71}

#: Section "Advantages of Segmentation over Search-Based Methods" (Fig. ``fig:astar``):
#: scene -> ((proposed low, high), (A* low, high)) total time ranges over its resolutions.
PAPER_ASTAR: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "s2": ((0.6, 2.6), (550.0, 8000.0)),
    "s3": ((25.0, 107.0), (650.0, 11000.0)),
}

#: Section "Runtime Reduction" (Fig. ``fig:np``): S3 and S4 with Algorithm 2 parallelised on
#: four cores ran "about 2.4 times" faster.
PAPER_PARALLEL_SPEEDUP = 2.4
