# Where multicast is blocked: unicast discovery to every host's address (initial peers).
dds: {domain: 7, discovery: peers}
orchestrator: {address: 10.0.0.10}
hosts:
  h1: {address: 10.0.0.1, launcher: ssh, ssh: ftc@10.0.0.1, run_dir: /var/lib/ftc/run}
  h2: {address: 10.0.0.2, launcher: ssh, ssh: ftc@10.0.0.2, run_dir: /var/lib/ftc/run}
  h3: {address: 10.0.0.3, launcher: ssh, ssh: ftc@10.0.0.3, run_dir: /var/lib/ftc/run}
placement: {leader: h1, plant: h1, followers: {1: h2, 2: h2}, default: h3}
