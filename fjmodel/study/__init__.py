"""The paper study (Section VI): its scenarios and published numbers, the search for the
reading that reproduces them, the reproduction report, the long runs, the printed
equations typed by hand and their comparison with the derived ones, and the figures."""
