# Personality TN (paper/pal2014.yaml personalities; A = preference for S, N, T, F).
name: TN                  # one of none, TS, TN, FS, FN
