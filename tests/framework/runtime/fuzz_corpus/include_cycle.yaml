include: [inc.yaml, graph.yaml]
nodes: {a: {plugin: ping, rate: 1}}
#%inc.yaml
include: graph.yaml
