# Personality none (paper/pal2014.yaml personalities; A = preference for S, N, T, F).
name: none                  # one of none, TS, TN, FS, FN
