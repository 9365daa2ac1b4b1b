# The sim stack's team messages stay on this machine: broadcast on the loopback network.
broadcast_address: "127.255.255.255"
