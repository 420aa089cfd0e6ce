a: !<tag:yaml.org,2002:int> 3
