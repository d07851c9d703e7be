"""The three agents of a PAL robot: commander (Table 3), driver (Table 5), gunner (Table 4)."""
