# Leader and plant on h1, followers on h2 and h3, SPDP multicast on the 10.0.0.0/24 LAN.
# The orchestrator runs on the machine with 10.0.0.10 and reaches the hosts over ssh
# (key-based login, BatchMode): see deploy/README.md.
dds: {domain: 7, discovery: multicast}
orchestrator: {address: 10.0.0.10}
hosts:
  h1: {address: 10.0.0.1, launcher: ssh, ssh: ftc@10.0.0.1, bin_dir: /usr/local/bin, run_dir: /var/lib/ftc/run}
  h2: {address: 10.0.0.2, launcher: ssh, ssh: ftc@10.0.0.2, bin_dir: /usr/local/bin, run_dir: /var/lib/ftc/run}
  h3: {address: 10.0.0.3, launcher: ssh, ssh: ftc@10.0.0.3, bin_dir: /usr/local/bin, run_dir: /var/lib/ftc/run}
placement:
  leader: h1
  plant: h1
  followers: {1: h2, 2: h2, 3: h3, 4: h3, 5: h3}
