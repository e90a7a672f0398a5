//! Run time against error (`vesaray bench`): placeholder.
