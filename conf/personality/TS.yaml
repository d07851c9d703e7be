# Personality TS (paper/pal2014.yaml personalities; A = preference for S, N, T, F).
name: TS                  # one of none, TS, TN, FS, FN
