a: 1
---
[unclosed
