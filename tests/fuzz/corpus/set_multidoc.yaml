a: {b: 1}
#set a.b=1
---
2
