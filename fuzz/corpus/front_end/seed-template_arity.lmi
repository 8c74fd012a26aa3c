// A template called with the wrong number of arguments.
def twice(X) = X + X;
var P: sym(2);
lmi c: twice(P, P) > 0;
//~ E0205 @4:8 template `twice` takes 1 argument, found 2
