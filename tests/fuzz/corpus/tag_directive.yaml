%TAG !e! tag:example.com,2000:
---
a: !e!x 1
