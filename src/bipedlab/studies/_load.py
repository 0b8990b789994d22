"""Importing this module registers every study (none is complete yet: the reproductions of
Tzafestas, Chevallereau and Yang are open issues)."""
