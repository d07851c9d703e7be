# Personality FN (paper/pal2014.yaml personalities; A = preference for S, N, T, F).
name: FN                  # one of none, TS, TN, FS, FN
