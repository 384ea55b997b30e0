# The paper's published numbers, transcribed from shared/paper/*.tex (tables by label).
# Times in s, [mean, std] over 30 trials unless said otherwise, measured by the paper in MATLAB.
# Read by nopath.bench.paper; tests/test_bench_paper.py checks every number against the .tex.

# Table tab:statistics: one row per resolution. S1's printed middle and last y counts (36, 39)
# do not match its caption's 0.75 and 0.5 unit steps; they are transcribed as printed.
table1_stats:
  s1:
    - {cells: [34, 20, 36], ns: 100, iterations: [11.76, 4.18], segmentation_s: [0.0, 0.0], total_s: [2.71, 0.94]}
    - {cells: [45, 36, 48], ns: 100, iterations: [17.1, 6.59], segmentation_s: [0.0, 0.0], total_s: [4.19, 1.45]}
    - {cells: [67, 39, 72], ns: 100, iterations: [28.33, 11.13], segmentation_s: [0.01, 0.0], total_s: [5.19, 1.93]}
  s2:
    - {cells: [36, 36, 36, 36], ns: 100, iterations: [1.0, 0.0], segmentation_s: [0.09, 0.0], total_s: [0.62, 0.06]}
    - {cells: [48, 48, 48, 48], ns: 100, iterations: [1.0, 0.0], segmentation_s: [0.31, 0.02], total_s: [0.89, 0.07]}
    - {cells: [72, 72, 72, 72], ns: 100, iterations: [1.0, 0.0], segmentation_s: [1.74, 0.1], total_s: [2.56, 0.12]}
  s3:
    - {cells: [36, 36, 36, 36], ns: 100, iterations: [1.47, 0.51], segmentation_s: [0.06, 0.0], total_s: [24.52, 9.18]}
    - {cells: [48, 48, 48, 48], ns: 100, iterations: [2.43, 0.62], segmentation_s: [0.2, 0.01], total_s: [42.93, 12.42]}
    - {cells: [72, 72, 72, 72], ns: 100, iterations: [3.57, 0.68], segmentation_s: [1.11, 0.05], total_s: [107.27, 19.99]}
  s4:
    - {cells: [36, 36, 36, 36], ns: 100, iterations: [1.2, 0.48], segmentation_s: [0.07, 0.0], total_s: [28.1, 12.87]}
    - {cells: [48, 48, 48, 48], ns: 100, iterations: [2.2, 0.85], segmentation_s: [0.21, 0.01], total_s: [56.31, 25.24]}
    - {cells: [72, 72, 72, 72], ns: 100, iterations: [3.43, 1.16], segmentation_s: [1.13, 0.02], total_s: [136.01, 49.23]}
  s5:
    - {cells: [36, 36, 36, 36, 36], ns: 100, iterations: [1.0, 0.0], segmentation_s: [4.43, 0.23], total_s: [5.67, 0.22]}
    - {cells: [48, 48, 48, 48, 48], ns: 100, iterations: [1.0, 0.0], segmentation_s: [20.94, 1.1], total_s: [23.55, 0.97]}
    - {cells: [72, 72, 72, 72, 72], ns: 100, iterations: [1.0, 0.0], segmentation_s: [224.46, 5.13], total_s: [255.82, 4.51]}
  s6:
    - {cells: [36, 36, 36, 36, 36], ns: 100, iterations: [1.26, 0.45], segmentation_s: [4.04, 0.22], total_s: [18.5, 7.38]}
    - {cells: [48, 48, 48, 48, 48], ns: 100, iterations: [1.83, 0.46], segmentation_s: [15.82, 0.56], total_s: [60.92, 15.03]}
    - {cells: [72, 72, 72, 72, 72], ns: 300, iterations: [1.0, 0.0], segmentation_s: [215.48, 31.35], total_s: [364.22, 24.57]}

# The d values of Table tab:d_vary (ns = 100) and the ns values of Table tab:ns_vary (d = 5).
sweep_d: [0, 3, 5, 8, 15, 25]
sweep_ns: [50, 80, 100, 150, 200, 300, 400]

# Table tab:d_vary: scene -> cells per joint -> [mean, std] total time for each d of sweep_d.
# The paper prints S4, 48^4, d = 3 as "58.86.34"; it is read as 58.86.
table2:
  s3:
    36: [[34.37, 13.2], [28.3, 6.88], [24.52, 9.18], [33.34, 8.8], [35.6, 15.61], [47.38, 18.91]]
    48: [[51.31, 13.39], [41.34, 16.14], [42.93, 12.42], [36.78, 9.65], [62.51, 24.14], [65.91, 17.11]]
    72: [[219.51, 26.75], [111.29, 20.76], [107.27, 19.99], [120.25, 25.37], [123.83, 30.56], [149.25, 33.48]]
  s4:
    36: [[47.54, 14.52], [30.98, 13.79], [28.1, 12.87], [38.89, 15.33], [40.14, 13.95], [48.72, 11.36]]
    48: [[102.84, 47.9], [58.86, 19.88], [56.31, 25.24], [68.72, 27.68], [71.14, 38.36], [90.57, 40.51]]
    72: [[247.61, 103.49], [146.93, 47.25], [136.01, 49.23], [122.25, 53.18], [131.17, 31.42], [149.83, 42.69]]

# Table tab:ns_vary: scene -> cells per joint -> [mean, std] total time for each ns of sweep_ns.
table3:
  s3:
    36: [[21.18, 6.03], [24.74, 8.02], [24.52, 9.18], [30.62, 12.61], [37.59, 14.0], [49.06, 2.09], [69.63, 3.07]]
    48: [[34.16, 13.64], [36.1, 11.88], [42.93, 12.42], [38.92, 12.47], [43.99, 17.48], [49.88, 10.83], [66.19, 1.79]]
    72: [[108.83, 23.1], [111.64, 29.98], [107.27, 19.99], [122.99, 21.87], [123.7, 27.04], [133.83, 35.44], [145.61, 41.36]]
  s4:
    36: [[27.97, 7.7], [29.69, 10.56], [28.1, 12.87], [34.09, 8.25], [49.17, 11.25], [74.66, 2.79], [103.42, 5.14]]
    48: [[54.53, 26.22], [70.27, 41.06], [56.31, 25.24], [61.24, 20.17], [65.59, 30.64], [96.08, 38.9], [106.97, 29.51]]
    72: [[127.87, 43.29], [122.83, 51.63], [136.01, 49.23], [132.97, 45.72], [151.96, 50.85], [135.72, 50.87], [162.05, 54.81]]

# Table tab:statistics2 (ns = 100, d = 5, proven in the 3-D C-space of joints 1-3):
# scene -> cells per joint -> [mean, std] total time.
table4:
  s7: {36: [5.08, 2.03], 48: [8.02, 1.69], 72: [14.08, 2.71]}
  s8: {36: [14.51, 4.57], 48: [20.1, 5.45], 72: [45.83, 23.81]}

# Table tab:feasible: feasible variant -> average RRT-Connect planning time (s); none for S7, S8.
table5: {s6_feasible: 2.69, s3_feasible: 39.51, s4_feasible: 119.71}

# Section "Advantages of Segmentation over Search-Based Methods" (Fig. fig:astar):
# scene -> total time ranges [low, high] over its resolutions, the proposed method and A*.
astar:
  s2: {proposed: [0.6, 2.6], astar: [550.0, 8000.0]}
  s3: {proposed: [25.0, 107.0], astar: [650.0, 11000.0]}
