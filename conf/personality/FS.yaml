# Personality FS (paper/pal2014.yaml personalities; A = preference for S, N, T, F).
name: FS                  # one of none, TS, TN, FS, FN
