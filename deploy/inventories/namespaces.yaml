# Hosts as Linux network namespaces on this machine (what tests/integration/test_multihost.py
# builds: namespaces joined by veth pairs and a bridge). Run the orchestrator in ftc-h0:
#   sudo ip netns exec ftc-h0 ftc run --hosts deploy/inventories/namespaces.yaml
dds: {domain: 17, discovery: multicast}
orchestrator: {address: 10.201.0.1}
hosts:
  h1: {address: 10.201.0.2, launcher: netns, netns: ftc-h1}
  h2: {address: 10.201.0.3, launcher: netns, netns: ftc-h2}
  h3: {address: 10.201.0.4, launcher: netns, netns: ftc-h3}
placement: {leader: h1, plant: h1, followers: {1: h2, 2: h2}, default: h3}
