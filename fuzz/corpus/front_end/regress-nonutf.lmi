var x: scalar;
lmi c: xÿ > 0;
