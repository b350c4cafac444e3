//! The explorer's side panels and top bar, one file each (`impl ExplorerApp` blocks).

mod controls;
mod info;
mod top_bar;
