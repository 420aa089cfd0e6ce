%YAML 1.2
%YAML 1.1
---
a: 1
