# configs/solar_panel_distributed.yaml with DDS Security on (docs/SECURITY.md): every host
# authenticates with its certificate from the test PKI, data is encrypted, and the permissions
# let only the arm host (the controller's process) write the driver's command topic
# sm/controller/command. Make the PKI first:
#   configs/security/make_test_pki.sh configs/security/pki
# (relative paths of every included file resolve against this file's folder: it lives in configs/)
include: solar_panel_distributed.yaml
graph: solar_panel_distributed_secure
security:
  identity_ca: security/pki/identity_ca.pem
  permissions_ca: security/pki/permissions_ca.pem
  governance: security/pki/governance.p7s
  permissions: security/pki/permissions.p7s
hosts:
  arm:
    {address: 198.51.100.1, multicast: false, max_participants: 10, lease_ms: 1000,
     security: {certificate: security/pki/arm.pem, private_key: security/pki/arm_key.pem}}
  perception:
    {address: 198.51.100.2, multicast: false, max_participants: 10, lease_ms: 1000,
     security: {certificate: security/pki/perception.pem, private_key: security/pki/perception_key.pem}}
  planner:
    {address: 198.51.100.3, multicast: false, max_participants: 10, lease_ms: 1000,
     security: {certificate: security/pki/planner.pem, private_key: security/pki/planner_key.pem}}
