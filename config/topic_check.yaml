# topic_check: receives pattern samples and checks every field (pairs with topic_pub).
topics: [all]      # topic names, or "all"
seed: 1            # pattern seed of the publisher
report_file: ""    # JSON report written 5x per second and at shutdown; empty: none
