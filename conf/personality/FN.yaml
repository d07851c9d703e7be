# Personality FN: Feeling-iNtuition (paper/pal2014.yaml personalities).
# A = the preferences (A_S, A_N, A_T, A_F) of Eq. 3: r_adj = r_base * (1 + A . tally[action]).
name: FN                  # the personality's name (folder names, case.json)
A: [0, 1, 0, 1]          # preference vector, entries >= 0 (the paper's are 0 or 1)
