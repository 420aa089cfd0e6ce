k: &k key
*k : 1
