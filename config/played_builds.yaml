# Builds that played a test game or a match (`naostack played VERSION`); preflight calls
# any other build no-go (paper §5.1).
played:
