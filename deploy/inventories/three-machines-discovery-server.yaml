# A Fast DDS Discovery Server started by ftc on h1 (fast-discovery-server from fastdds-tools);
# use `server: {address: A, port: P}` instead of `host:` to point at an existing one.
dds:
  domain: 7
  discovery: server
  server: {host: h1, port: 11811}
orchestrator: {address: 10.0.0.10}
hosts:
  h1: {address: 10.0.0.1, launcher: ssh, ssh: ftc@10.0.0.1, run_dir: /var/lib/ftc/run}
  h2: {address: 10.0.0.2, launcher: ssh, ssh: ftc@10.0.0.2, run_dir: /var/lib/ftc/run}
  h3: {address: 10.0.0.3, launcher: ssh, ssh: ftc@10.0.0.3, run_dir: /var/lib/ftc/run}
placement: {leader: h1, plant: h1, followers: {1: h2, 2: h2}, default: h3}
